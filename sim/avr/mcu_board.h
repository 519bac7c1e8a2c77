// mcu_board.h — one real board image on a simulated ATmega2560, wired to the shared plant.
//
// The board reads the plant the way the firmware does: PWM duty from the timers' compare
// registers, DIR and EN from the port registers, encoder lines and DIAG as input pins (pin-change
// interrupts fire as on the chip), current sense and accelerometers as ADC millivolts sampled when
// a conversion starts. Everything else (UART bridge, EEPROM file and busy time, GPIOR0 markers,
// stack painting) serves the host and the measurements.
#pragma once
#include <stdint.h>
#include <stdio.h>

#include <deque>
#include <string>
#include <unordered_map>
#include <vector>

#include "boards/mcu.h"
#include "frame_tracker.h"
#include "marker_stats.h"
#include "pin_map.h"
#include "serial_bridge.h"

struct avr_t;
struct avr_irq_t;
struct avr_ioport_t;

namespace synhand {
namespace plant {
class World;
}
namespace simavr {

struct BoardOptions {
  std::string elf;
  std::string eeprom_path;     // "" = not persisted
  uint32_t eeprom_write_us = SYNHAND_EEPROM_WRITE_US;  // the chip's (boards/mcu.h); 0 = simavr's instant writes
  bool strict_level_int = false;    // keep simavr's per-cycle low-level re-check of INTn
  std::string profile_path;         // "" = off; else a flat cycle profile by program address at exit
  int profile_span = -1;            // a MarkerStats span: profile only inside it, ISRs excluded (-1 = all)
  uint64_t seed = 1;
};

// Per-byte line noise, the same model as the native simulator (sim/board/sim_hal.h).
struct Noise {
  double corrupt = 0, drop = 0, duplicate = 0;
};

class McuBoard {
 public:
  McuBoard(const BoardPins& pins, plant::World* world, const BoardOptions& opt);
  ~McuBoard();
  McuBoard(const McuBoard&) = delete;
  McuBoard& operator=(const McuBoard&) = delete;

  bool load(std::string* err);
  const BoardPins& pins() const { return pins_; }
  const char* name() const { return pins_.name; }
  avr_t* avr() { return avr_; }
  uint64_t cycle() const;

  // Runs the core up to (at least) this cycle.
  void run_until(uint64_t cycle);
  // Registers -> plant (after a slice), plant -> pins (after the plant stepped). slice: cycles
  // of the next slice, over which encoder edges are spread.
  void apply_outputs();
  void update_inputs(uint64_t slice_cycles);

  // cause: protocol ResetCause (1 power-on, 2 external).
  void reset(int cause);

  // ---- the host link ----
  SerialBridge& bridge() { return bridge_; }
  std::deque<uint8_t>& from_host() { return from_host_; }
  void feed_uart();          // moves queued host bytes into the UART while it accepts them
  void set_noise(const Noise& n) { noise_ = n; }
  void set_eeprom_write_us(uint32_t us) { opt_.eeprom_write_us = us; }

  // ---- persistence and statistics ----
  void save_eeprom();
  bool eeprom_dirty() const { return eeprom_dirty_; }
  void reset_stats();
  void write_stats_json(FILE* f);
  uint32_t eeprom_writes() const { return eeprom_writes_; }

 private:
  // A port whose input pins the harness drives (encoder lines, DIAG).
  struct DrivenPort {
    char name = 0;
    avr_ioport_t* port = nullptr;
    avr_irq_t* irq[8] = {};
    uint8_t mask = 0, value = 0;
  };
  struct Encoder {
    int phase = 0;         // what the pins show now (plant Gray order)
    int32_t count = 0;     // the plant's count those pins stand for
    int pending = 0;       // steps still to emit in this slice
    int dir = 0;
    uint64_t next_due = 0, interval = 0;
  };
  struct Drive {
    bool valid = false, en = false;
    int16_t duty = 0;
  };

  static void on_uart_out(avr_irq_t* irq, uint32_t v, void* p);
  static void on_uart_xon(avr_irq_t* irq, uint32_t v, void* p);
  static void on_uart_xoff(avr_irq_t* irq, uint32_t v, void* p);
  static void on_adc_trigger(avr_irq_t* irq, uint32_t v, void* p);
  static void on_gpior0(avr_t* avr, uint16_t addr, uint8_t v, void* p);
  static void on_interrupt_running(avr_irq_t* irq, uint32_t vector, void* p);
  static void on_eecr(avr_t* avr, uint16_t addr, uint8_t v, void* p);
  static uint64_t on_eeprom_done(avr_t* avr, uint64_t when, void* p);
  static uint64_t on_encoder_timer(avr_t* avr, uint64_t when, void* p);
  static void on_avr_reset(avr_t* avr);

  void after_reset();
  void configure_core();
  bool wire_pin_change_interrupt(std::string* err);
  DrivenPort* driven_port(char name);
  void drive_pin(const Pin& pin, bool level);
  void force_driven_pins();
  void set_encoder_phase(int ch, int phase);
  void schedule_encoder_timer();
  bool out_level(const Pin& p) const;
  int16_t pwm_permille(const Pin& pin, uint16_t ocr) const;
  uint16_t servo_pulse_us(const ServoPins& s) const;
  void paint_stack();
  uint16_t scan_stack();
  uint16_t adc_millivolts(int channel) const;
  double uniform();
  uint64_t rng_next();

  BoardPins pins_;
  plant::World* world_;
  BoardOptions opt_;
  avr_t* avr_ = nullptr;
  std::vector<uint64_t> profile_;  // cycles spent at each word address (the --profile option)
  void (*core_reset_)(avr_t*) = nullptr;

  // UART
  avr_irq_t* uart_in_ = nullptr;
  bool xoff_ = false;
  std::deque<uint8_t> from_host_;
  SerialBridge bridge_;
  Noise noise_;
  uint64_t rng_;
  uint64_t rx_bytes_ = 0, tx_bytes_ = 0, xoff_events_ = 0;
  FrameTracker host_frames_, board_frames_;
  std::unordered_map<uint16_t, uint64_t> pending_cmds_;
  Samples rtt_;

  // ADC: channel -> plant source; channels 8..15 are converted on a spare channel's slot.
  avr_irq_t* adc_in_[8] = {};
  int adc_spare_ = -1;
  int adc_source_[16];  // -1 none, 0..3 current sense of that driver channel, 16+axis accelerometer

  // Pins
  DrivenPort ports_[6];
  int n_ports_ = 0;
  Encoder enc_[4];
  bool pcint_wired_ = false;  // the harness wired the encoder port's pin-change interrupt
  Drive drive_[4];
  uint16_t servo_us_[4] = {};

  // EEPROM
  uint8_t* eeprom_ = nullptr;  // simavr's own buffer
  uint16_t eeprom_size_ = 0;
  void (*eecr_write_)(avr_t*, uint16_t, uint8_t, void*) = nullptr;
  void* eecr_param_ = nullptr;
  bool eeprom_busy_ = false;
  bool eeprom_dirty_ = false;
  uint32_t eeprom_writes_ = 0;
  std::vector<uint32_t> cell_writes_;

  // Stack and RAM
  uint16_t heap_start_ = 0;  // _end: first byte after .data/.bss/.noinit
  uint16_t lowest_sp_ = 0xFFFF;  // lowest painted byte ever overwritten
  uint8_t pending_cause_ = 0;

  MarkerStats markers_;
  uint64_t stats_since_cycle_ = 0;
  uint32_t resets_[6] = {};
};

}  // namespace simavr
}  // namespace synhand
