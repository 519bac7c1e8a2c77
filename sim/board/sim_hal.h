// sim_hal.h — the firmware's hardware interface on a simulated ATmega2560 board: a µs clock
// owned by the simulation, a UART that moves bytes at the line rate with the AVR build's
// buffer sizes (and optional line noise), an EEPROM with the chip's 3.3 ms write time, a
// persistence file and an injectable power cut, and the pins wired to a BoardPlant.
#pragma once
#include <stdint.h>
#include <stdio.h>

#include "boards/mcu.h"

#include <deque>
#include <string>

#include "board/board_plant.h"
#include "board/byte_fifo.h"
#include "core/hal.h"
#include "core/link/frame.h"

namespace synhand {
namespace sim {

// Deterministic noise source for the link (xorshift64*).
class LinkRng {
 public:
  explicit LinkRng(uint64_t seed) : s_(seed ? seed : 0x9E3779B97F4A7C15ull) {}
  uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 0x2545F4914F6CDD1Dull;
  }
  double uniform() { return (next() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  uint64_t s_;
};

struct LinkNoise {
  double p_corrupt = 0;    // per byte: one random bit flipped
  double p_drop = 0;       // per byte: lost
  double p_duplicate = 0;  // per byte: delivered twice
};

class SimHal final : public Hal {  // final: owned and deleted as itself (SimBoard)
 public:
  static const uint16_t kRxBuffer = SYNHAND_UART_RX_SIZE;  // the AVR build's rings (boards/mcu.h)
  static const uint16_t kTxBuffer = SYNHAND_UART_TX_SIZE;
  static const uint16_t kEepromSize = 4096;

  SimHal(BoardPlant& plant, bool has_accel, const std::string& eeprom_path, uint64_t seed);
  ~SimHal();

  // ---- driven by the simulation ----
  void set_time_us(uint64_t t) { now_us_ = t; }
  // A reset restarts the board's clock from 0, as a Mega's millis()/micros() do (the world's
  // time goes on).
  void restart_clock() { clock_zero_us_ = now_us_; }
  void start_io_at(uint64_t t) { last_io_us_ = t; }
  void advance_io(uint64_t now_us);  // moves UART bytes and finishes EEPROM writes up to now
  void host_write(const uint8_t* p, size_t n);  // bytes from the host, queued for the line
  size_t host_read(uint8_t* p, size_t max);     // bytes that have reached the host
  size_t host_pending() const { return to_host_.size(); }
  void set_noise(const LinkNoise& n) { noise_ = n; }
  void set_eeprom_write_us(uint32_t us) { eeprom_write_us_ = us; }
  // After n more EEPROM bytes complete, the next write is torn by a power cut.
  void arm_power_cut(int32_t n) { power_cut_after_ = n; }
  bool power_cut_fired() { bool f = power_cut_fired_; power_cut_fired_ = false; return f; }
  bool reboot_requested() { bool r = reboot_requested_; reboot_requested_ = false; return r; }
  void on_reset(uint8_t cause);  // the MCU reset: buffers cleared, cause recorded
  uint32_t eeprom_bytes_written() const { return eeprom_writes_; }
  // Completed writes per cell since the simulation began (resets do not clear it): the wear.
  uint32_t eeprom_wear(uint16_t a) const { return a < kEepromSize ? eeprom_wear_[a] : 0; }
  uint8_t eeprom_peek(uint16_t a) const { return eeprom_[a]; }
  // Bytes the board has sent and received on the wire (after noise), for the byte budget.
  uint64_t wire_bytes_to_host() const { return wire_tx_; }
  // Ground truth for soaks, while tapped: the bytes the board put on the line (before noise),
  // and every frame the board's own decoder accepted from what its UART received (after noise),
  // as records of length u8 then version | id | seq | payload. Read drains them.
  void set_tap(bool on);
  size_t tap_read_sent(uint8_t* p, size_t max) { return drain(tap_sent_, p, max); }
  size_t tap_read_accepted(uint8_t* p, size_t max) { return drain(tap_accepted_, p, max); }

  // ---- Hal ----
  uint32_t micros() override { return static_cast<uint32_t>(now_us_ - clock_zero_us_); }
  int16_t serial_read() override { return rx_.pop(); }
  uint16_t serial_write(const uint8_t* data, uint16_t n) override;
  uint16_t serial_tx_free() override { return tx_.free(); }
  uint16_t serial_rx_dropped() override { uint16_t d = rx_dropped_; rx_dropped_ = 0; return d; }
  void motor_set(uint8_t ch, int16_t duty) override;
  void motor_enable(uint8_t ch, bool on) override;
  bool motor_diag_ok(uint8_t ch) override { return plant_.driver_ok(ch); }
  int32_t encoder_count(uint8_t ch) override { return plant_.encoder_count(ch); }
  uint16_t encoder_invalid(uint8_t ch) override { return plant_.encoder_invalid(ch); }
  uint16_t adc_current(uint8_t ch) override { return plant_.current_adc(ch); }
  uint16_t adc_accel(uint8_t axis) override { return plant_.accel_adc(axis); }
  bool has_accel() override { return has_accel_; }
  void servo_set_pulse_us(uint8_t ch, uint16_t us) override { plant_.set_servo_pulse(ch, us); }
  bool eeprom_ready() override { return !eeprom_busy_; }
  uint8_t eeprom_read(uint16_t addr) override { return addr < kEepromSize ? eeprom_[addr] : 0xFF; }
  void eeprom_write(uint16_t addr, uint8_t value) override;
  void watchdog_kick() override { last_kick_us_ = now_us_; }
  void reboot() override { reboot_requested_ = true; }
  uint8_t reset_cause() override { return reset_cause_; }
  uint64_t last_kick_us() const { return last_kick_us_; }

 private:
  void deliver(std::deque<uint8_t>& from, std::deque<uint8_t>* to_host, bool to_board);
  void tap_received(uint8_t b);
  static size_t drain(std::deque<uint8_t>& q, uint8_t* p, size_t max);
  void persist(uint16_t addr);

  BoardPlant& plant_;
  bool has_accel_;
  uint64_t now_us_ = 0;
  uint64_t clock_zero_us_ = 0;  // the world's time at the last reset
  uint64_t last_io_us_ = 0;
  double rx_credit_ = 0, tx_credit_ = 0;  // byte times available on each direction of the line
  bool enabled_[4] = {false, false, false, false};
  int16_t duty_[4] = {0, 0, 0, 0};
  std::deque<uint8_t> from_host_, to_host_;
  ByteFifo<kRxBuffer> rx_;
  ByteFifo<kTxBuffer> tx_;
  uint16_t rx_dropped_ = 0;
  LinkNoise noise_;
  LinkRng rng_;
  uint64_t wire_tx_ = 0;
  bool tap_ = false;
  std::deque<uint8_t> tap_sent_, tap_accepted_;
  FrameDecoder tap_decoder_;  // the firmware's decoder, fed what the firmware's is fed

  uint8_t eeprom_[kEepromSize];
  bool eeprom_busy_ = false;
  uint64_t eeprom_done_us_ = 0;
  uint16_t eeprom_addr_ = 0;
  uint8_t eeprom_value_ = 0;
  uint32_t eeprom_write_us_ = SYNHAND_EEPROM_WRITE_US;  // the chip's (boards/mcu.h)
  uint32_t eeprom_writes_ = 0;
  uint32_t eeprom_wear_[kEepromSize] = {};
  int32_t power_cut_after_ = -1;
  bool power_cut_fired_ = false;
  FILE* eeprom_file_ = nullptr;

  bool reboot_requested_ = false;
  uint8_t reset_cause_ = HAL_RESET_POWER_ON;
  uint64_t last_kick_us_ = 0;
};

}  // namespace sim
}  // namespace synhand
