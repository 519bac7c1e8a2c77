// gpio.h — a pin named PORT, BIT in the pin maps becomes its PINx address and a bit mask here.
#pragma once
#include <avr/io.h>
#include <stdint.h>
#include <util/atomic.h>

namespace synhand {
namespace avr {

// On the ATmega2560 every port's DDRx and PORTx follow its PINx (PINx + 1, PINx + 2), so one
// address names all three and a pin table stays small.
struct GpioPin {
  volatile uint8_t* pin;
  uint8_t mask;
};

// Ports H..L sit above the I/O space, where the compiler cannot use sbi/cbi: their
// read-modify-write is three instructions, so it is made atomic in case an ISR ever writes the
// same port.
inline void gpio_make_output(const GpioPin& p) {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { p.pin[1] |= p.mask; }
}
inline void gpio_write(const GpioPin& p, bool high) {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    if (high) p.pin[2] |= p.mask;
    else p.pin[2] &= static_cast<uint8_t>(~p.mask);
  }
}
// Flips an output: a 1 written to PINx toggles PORTx's bit (ATmega2560 datasheet 13.2.2), one
// store that touches no other pin, so no read-modify-write and no lock. For a caller that knows
// the pin's level.
inline void gpio_toggle(const GpioPin& p) { *p.pin = p.mask; }
inline void gpio_make_input_pullup(const GpioPin& p) {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    p.pin[1] &= static_cast<uint8_t>(~p.mask);
    p.pin[2] |= p.mask;
  }
}
inline bool gpio_read(const GpioPin& p) { return (*p.pin & p.mask) != 0; }

}  // namespace avr
}  // namespace synhand

// SYNHAND_GPIO(SHIELD_CH0_EN) with SHIELD_CH0_EN defined as "E, 4" -> { &PINE, 1 << 4 }.
#define SYNHAND_GPIO(pin_and_bit) SYNHAND_GPIO_(pin_and_bit)
#define SYNHAND_GPIO_(port, bit) { &PIN##port, static_cast<uint8_t>(1u << (bit)) }
// The registers of a port letter: SYNHAND_PORT_REG(PIN, K) -> PINK.
#define SYNHAND_PORT_REG(reg, port) SYNHAND_PORT_REG_(reg, port)
#define SYNHAND_PORT_REG_(reg, port) reg##port
