// motors.cpp — TB9051FTG channels on Timer4 (channels 0, 1) and Timer3 (channels 2, 3).
#include "avr/motors.h"

#include <avr/io.h>

#include "avr/defaults.h"
#include "avr/gpio.h"
#include "boards/board.h"

namespace synhand {
namespace avr {

namespace {

struct Driver {
  GpioPin en, dir, diag, pwm;
  volatile uint16_t* ocr;
};

const Driver kDrivers[SHIELD_DRIVER_CHANNELS] = {
  { SYNHAND_GPIO(SHIELD_CH0_EN), SYNHAND_GPIO(SHIELD_CH0_DIR), SYNHAND_GPIO(SHIELD_CH0_DIAG),
    SYNHAND_GPIO(SHIELD_CH0_PWM), &SHIELD_CH0_OCR },
  { SYNHAND_GPIO(SHIELD_CH1_EN), SYNHAND_GPIO(SHIELD_CH1_DIR), SYNHAND_GPIO(SHIELD_CH1_DIAG),
    SYNHAND_GPIO(SHIELD_CH1_PWM), &SHIELD_CH1_OCR },
  { SYNHAND_GPIO(SHIELD_CH2_EN), SYNHAND_GPIO(SHIELD_CH2_DIR), SYNHAND_GPIO(SHIELD_CH2_DIAG),
    SYNHAND_GPIO(SHIELD_CH2_PWM), &SHIELD_CH2_OCR },
  { SYNHAND_GPIO(SHIELD_CH3_EN), SYNHAND_GPIO(SHIELD_CH3_DIR), SYNHAND_GPIO(SHIELD_CH3_DIAG),
    SYNHAND_GPIO(SHIELD_CH3_PWM), &SHIELD_CH3_OCR },
};

const int16_t kDutyMax = 1000;  // per mille, proto::kPwmMax
// per mille -> compare value as a Q16 factor: TOP / 1000 without a division at run time (a
// 32-bit division costs about 600 cycles, four times a tick). For TOP = 400 the factor is
// 26214 (0.39999): mag * 0.4 never lies within 0.1 of a rounding boundary, so the result is
// round(mag * 0.4) exactly.
const uint32_t kDutyToOcrQ16 = (static_cast<uint32_t>(SYNHAND_MOTOR_PWM_TOP) * 65536ul + kDutyMax / 2) / kDutyMax;

uint8_t dir_high;  // bit ch: channel ch's DIR pin is high (motors_begin drives them all low)

}  // namespace

void motors_begin() {
  // D2 (INT4) and D3 (INT5) carry EN and PWM. The INTn inputs reset to low-level sensing, and
  // simavr then re-checks a low pin on every cycle, enabled or not (a simulation at 0.6x real
  // time instead of 4x), once a pin has gone low in that mode. Any-edge sensing, set before
  // any pin is driven, costs nothing on the chip (the interrupts stay masked).
  EIMSK = 0;
  EICRA = _BV(ISC30) | _BV(ISC20) | _BV(ISC10) | _BV(ISC00);
  EICRB = _BV(ISC70) | _BV(ISC60) | _BV(ISC50) | _BV(ISC40);
  EIFR = 0xFF;
  dir_high = 0;  // every DIR pin driven low below
  for (uint8_t ch = 0; ch < SHIELD_DRIVER_CHANNELS; ++ch) {
    const Driver& d = kDrivers[ch];
    gpio_write(d.en, false);
    gpio_make_output(d.en);
    gpio_write(d.dir, false);
    gpio_make_output(d.dir);
    gpio_write(d.pwm, false);
    gpio_make_output(d.pwm);
    gpio_make_input_pullup(d.diag);
    *d.ocr = 0;
  }
  // Mode 10: phase-correct PWM, TOP = ICRn, clk/1 -> 16 MHz / (2 * TOP) = 20 kHz. The compare
  // registers update at TOP, so a new duty never cuts a pulse short. Clear on up-count match.
  TCCR4B = 0;
  TCCR4A = _BV(COM4A1) | _BV(COM4B1) | _BV(WGM41);
  ICR4 = SYNHAND_MOTOR_PWM_TOP;
  TCNT4 = 0;
  TCCR3B = 0;
  TCCR3A = _BV(COM3A1) | _BV(COM3C1) | _BV(WGM31);
  ICR3 = SYNHAND_MOTOR_PWM_TOP;
  TCNT3 = 0;
  // Both timers start together so that their periods stay in step.
  TCCR4B = _BV(WGM43) | _BV(CS40);
  TCCR3B = _BV(WGM33) | _BV(CS30);
}

void motor_set_duty(uint8_t ch, int16_t duty) {
  if (ch >= BOARD_DC) return;
  const Driver& d = kDrivers[ch];
  const bool reverse = duty < 0;
  uint16_t mag = static_cast<uint16_t>(reverse ? -duty : duty);
  if (mag > kDutyMax) mag = kDutyMax;
  const uint16_t ocr = static_cast<uint16_t>((mag * kDutyToOcrQ16 + 0x8000u) >> 16);
  // DIR is written when it changes only.
  const uint8_t bit = static_cast<uint8_t>(1u << ch);
  if (reverse != ((dir_high & bit) != 0)) {
    gpio_toggle(d.dir);  // its level is dir_high's bit: a toggle sets it
    dir_high = static_cast<uint8_t>(dir_high ^ bit);
  }
  // No ISR touches the timers, so the 16-bit compare write needs no lock.
  *d.ocr = ocr;
}

void motor_set_enabled(uint8_t ch, bool on) {
  if (ch >= BOARD_DC) return;
  gpio_write(kDrivers[ch].en, on);
}

bool motor_diag_ok(uint8_t ch) {
  if (ch >= BOARD_DC) return true;
  return gpio_read(kDrivers[ch].diag);
}

}  // namespace avr
}  // namespace synhand
