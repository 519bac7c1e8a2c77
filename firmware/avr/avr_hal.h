// avr_hal.h — the core's hardware interface (core/hal.h) on the ATmega2560, one module per concern.
#pragma once
#include <stdint.h>

#include "avr/cycle_markers.h"
#include "core/hal.h"

namespace synhand {

class AvrHal final : public Hal {
 public:
  // Brings up every peripheral of the board (pin map: boards/board.h) and enables interrupts.
  // Call once from setup(), before Firmware::begin().
  void begin();

  uint32_t micros() override;

  int16_t serial_read() override;
  uint8_t serial_read_frame(uint8_t* dst, uint8_t max) override;
  uint16_t serial_write(const uint8_t* data, uint16_t n) override;
  uint16_t serial_tx_free() override;
  uint8_t* serial_tx_claim(uint16_t n, uint16_t spare) override;
  void serial_tx_commit(uint16_t n) override;
  uint16_t serial_rx_dropped() override;

  void motor_set(uint8_t ch, int16_t duty) override;
  void motor_enable(uint8_t ch, bool on) override;
  bool motor_diag_ok(uint8_t ch) override;

  int32_t encoder_count(uint8_t ch) override;
  uint16_t encoder_invalid(uint8_t ch) override;
  uint16_t adc_current(uint8_t ch) override;
  uint16_t adc_accel(uint8_t axis) override;
  bool has_accel() override;

  void servo_set_pulse_us(uint8_t ch, uint16_t pulse_us) override;

  bool eeprom_ready() override;
  uint8_t eeprom_read(uint16_t addr) override;
  void eeprom_write(uint16_t addr, uint8_t value) override;

  void watchdog_kick() override;
  void reboot() override;
  uint8_t reset_cause() override;
  void trace(uint8_t mark) override { SYNHAND_MARK(mark); }
};

}  // namespace synhand
