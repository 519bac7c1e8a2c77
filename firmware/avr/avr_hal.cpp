// avr_hal.cpp — AvrHal forwards each call of the interface to the module that owns the hardware.
#include "avr/avr_hal.h"

#include <Arduino.h>
#include <avr/interrupt.h>
#include <avr/io.h>

#include "avr/analog.h"
#include "avr/eeprom_io.h"
#include "avr/encoders.h"
#include "avr/motors.h"
#include "avr/reset_cause.h"
#include "avr/servos.h"
#include "avr/uart0.h"
#include "avr/watchdog.h"
#include "boards/board.h"

namespace synhand {

void AvrHal::begin() {
  cli();
  // Arduino's init() left Timer2 running for analogWrite(); nothing here uses it.
  TCCR2B = 0;
  TCCR2A = 0;
  avr::motors_begin();
  avr::servos_begin();
  avr::encoders_begin();
  avr::analog_begin();
  avr::uart0_begin();
  avr::watchdog_begin();
  sei();
}

// Arduino's Timer0 clock: 4 us resolution, about 58 cycles a call.
uint32_t AvrHal::micros() { return ::micros(); }

int16_t AvrHal::serial_read() { return avr::uart0_read(); }
uint8_t AvrHal::serial_read_frame(uint8_t* dst, uint8_t max) { return avr::uart0_read_frame(dst, max); }
uint16_t AvrHal::serial_write(const uint8_t* data, uint16_t n) { return avr::uart0_write(data, n); }
uint16_t AvrHal::serial_tx_free() { return avr::uart0_tx_free(); }
uint8_t* AvrHal::serial_tx_claim(uint16_t n, uint16_t spare) { return avr::uart0_tx_claim(n, spare); }
void AvrHal::serial_tx_commit(uint16_t n) { avr::uart0_tx_commit(n); }
uint16_t AvrHal::serial_rx_dropped() { return avr::uart0_take_dropped(); }

void AvrHal::motor_set(uint8_t ch, int16_t duty) { avr::motor_set_duty(ch, duty); }
void AvrHal::motor_enable(uint8_t ch, bool on) { avr::motor_set_enabled(ch, on); }
bool AvrHal::motor_diag_ok(uint8_t ch) { return avr::motor_diag_ok(ch); }

int32_t AvrHal::encoder_count(uint8_t ch) { return avr::encoder_read_count(ch); }
uint16_t AvrHal::encoder_invalid(uint8_t ch) { return avr::encoder_read_invalid(ch); }

uint16_t AvrHal::adc_current(uint8_t ch) {
  // The current-sense slots come first in the channel list, in driver-channel order.
  return ch < BOARD_DC ? avr::analog_latest(ch) : 0;
}

uint16_t AvrHal::adc_accel(uint8_t axis) {
#if BOARD_HAS_ACCEL
  return axis < 6 ? avr::analog_latest(static_cast<uint8_t>(BOARD_ADC_ACCEL0 + axis)) : 0;
#else
  (void)axis;
  return 0;
#endif
}

bool AvrHal::has_accel() { return BOARD_HAS_ACCEL != 0; }

void AvrHal::servo_set_pulse_us(uint8_t ch, uint16_t pulse_us) { avr::servo_set_pulse(ch, pulse_us); }

bool AvrHal::eeprom_ready() { return avr::eeprom_idle(); }
uint8_t AvrHal::eeprom_read(uint16_t addr) { return avr::eeprom_get(addr); }
void AvrHal::eeprom_write(uint16_t addr, uint8_t value) { avr::eeprom_put(addr, value); }

void AvrHal::watchdog_kick() { avr::watchdog_feed(); }
void AvrHal::reboot() { avr::watchdog_reboot(); }
uint8_t AvrHal::reset_cause() { return avr::reset_cause(); }

}  // namespace synhand
