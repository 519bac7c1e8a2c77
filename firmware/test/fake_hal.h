// fake_hal.h — a scriptable Hal for unit tests of the core: a settable clock, byte queues
// for the serial port, sensor values to set, recorded outputs, a 4 KB EEPROM with a busy time.
#pragma once
#include <stdint.h>
#include <string.h>

#include <deque>
#include <vector>

#include "boards/mcu.h"
#include "core/hal.h"

struct FakeHal : public synhand::Hal {
  uint32_t now = 0;
  std::deque<uint8_t> rx;
  std::vector<uint8_t> tx;
  uint16_t tx_room = 512;
  uint16_t rx_lost = 0;
  int16_t duty[4] = {0, 0, 0, 0};
  bool enabled[4] = {false, false, false, false};
  bool diag_ok[4] = {true, true, true, true};
  int32_t enc[4] = {0, 0, 0, 0};
  uint16_t enc_bad[4] = {0, 0, 0, 0};
  uint16_t cur_adc[4] = {0, 0, 0, 0};
  uint16_t acc_adc[6] = {338, 338, 399, 338, 338, 399};
  bool accel = false;
  uint16_t servo_us[4] = {0, 0, 0, 0};
  uint8_t eeprom[4096];
  uint32_t eeprom_busy_until = 0;
  uint32_t eeprom_write_us = SYNHAND_EEPROM_WRITE_US;
  bool eeprom_broken = false;  // writes take their time but change nothing (a worn-out chip)
  int kicks = 0;
  bool rebooted = false;
  uint8_t cause = synhand::HAL_RESET_POWER_ON;

  FakeHal() { memset(eeprom, 0xFF, sizeof eeprom); }

  void feed(const uint8_t* p, size_t n) { rx.insert(rx.end(), p, p + n); }

  // What micros() returns next, one value a call, before it returns `now` again (each value also
  // becomes `now`): a pass of the firmware whose work takes time.
  std::deque<uint32_t> clock_script;
  uint32_t micros() override {
    if (!clock_script.empty()) {
      now = clock_script.front();
      clock_script.pop_front();
    }
    return now;
  }
  int16_t serial_read() override {
    if (rx.empty()) return -1;
    uint8_t b = rx.front();
    rx.pop_front();
    return b;
  }
  uint16_t serial_write(const uint8_t* d, uint16_t n) override {
    uint16_t k = n < tx_room ? n : tx_room;
    tx.insert(tx.end(), d, d + k);
    return k;
  }
  uint16_t serial_tx_free() override { return tx_room; }
  // Frames written in place (the board's path): filled with a marker so a byte the sender
  // failed to write shows.
  std::vector<uint8_t> claimed;
  uint8_t* serial_tx_claim(uint16_t n, uint16_t spare) override {
    if (n + spare > tx_room) return nullptr;
    claimed.assign(n, 0xA5);
    return claimed.data();
  }
  void serial_tx_commit(uint16_t n) override { tx.insert(tx.end(), claimed.begin(), claimed.begin() + n); }
  uint16_t serial_rx_dropped() override { uint16_t r = rx_lost; rx_lost = 0; return r; }
  void motor_set(uint8_t ch, int16_t d) override { duty[ch] = d; }
  void motor_enable(uint8_t ch, bool on) override { enabled[ch] = on; }
  bool motor_diag_ok(uint8_t ch) override { return diag_ok[ch]; }
  int32_t encoder_count(uint8_t ch) override { return enc[ch]; }
  uint16_t encoder_invalid(uint8_t ch) override { return enc_bad[ch]; }
  uint16_t adc_current(uint8_t ch) override { return cur_adc[ch]; }
  uint16_t adc_accel(uint8_t a) override { return acc_adc[a]; }
  bool has_accel() override { return accel; }
  void servo_set_pulse_us(uint8_t ch, uint16_t us) override { servo_us[ch] = us; }
  bool eeprom_ready() override { return static_cast<int32_t>(now - eeprom_busy_until) >= 0; }
  uint8_t eeprom_read(uint16_t a) override { return eeprom[a & 4095]; }
  void eeprom_write(uint16_t a, uint8_t v) override {
    if (!eeprom_broken) eeprom[a & 4095] = v;
    eeprom_busy_until = now + eeprom_write_us;
  }
  void watchdog_kick() override { ++kicks; }
  void reboot() override { rebooted = true; }
  uint8_t reset_cause() override { return cause; }
};
