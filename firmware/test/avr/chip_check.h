// chip_check.h — what the on-chip check programs of this folder share: printf to USART0 (polled,
// no interrupts), a xorshift32 source of test values, and the end (the verdict printed, then a
// sleep with interrupts off, on which simavr exits by itself).
#pragma once
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdint.h>
#include <stdio.h>

namespace chip_check {

inline int put(char c, FILE*) {
  while (!(UCSR0A & (1 << UDRE0))) {
  }
  UDR0 = c;
  return 0;
}

inline FILE* out() {
  static FILE f;
  static bool ready = false;
  if (!ready) {
    UCSR0B = 1 << TXEN0;
    fdev_setup_stream(&f, put, nullptr, _FDEV_SETUP_WRITE);
    ready = true;
  }
  return &f;
}

class XorShift32 {
 public:
  explicit XorShift32(uint32_t seed) : s_(seed) {}
  uint32_t operator()() {
    s_ ^= s_ << 13;
    s_ ^= s_ >> 17;
    s_ ^= s_ << 5;
    return s_;
  }

 private:
  uint32_t s_;
};

// Prints "PASS <n>" when passed (a failure printed its own line), then stops the chip.
inline void finish(bool passed, uint32_t n) {
  if (passed) fprintf(out(), "PASS %lu\n", static_cast<unsigned long>(n));
  cli();
  sleep_cpu();
  for (;;) {
  }
}

}  // namespace chip_check
