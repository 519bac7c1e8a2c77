// fixed_point_check.cpp — the AVR-only inline assembly of core/control/fixed_point.h checked on
// the chip (under simavr) against plain C: the multiplies against the compiler's own 64-bit
// product, the saturating and wrapping 16-bit sums and differences against 32-bit arithmetic; edge values, every
// 16-bit a against a set of b, and pseudo-random pairs. Prints "PASS <n>" or the first failure on
// USART0, then sleeps. Built and run by tests/avr/test_asm_on_chip_avr.py.
#include <stdint.h>
#include <stdio.h>

#include "chip_check.h"
#include "core/control/fixed_point.h"

using synhand::add_sat16;
using synhand::mul16x16su;
using synhand::mul16x32;
using synhand::mul16x8_hi16;
using synhand::mulu16x16;
using synhand::mulu16x32;
using synhand::mulu16x8_hi16;
using synhand::mulu16x8_lo16;
using synhand::sub_sat16;

namespace {

chip_check::XorShift32 next(0x12345678u);

// Laundered through volatile, so the compiler cannot fold or narrow the reference.
volatile int16_t va;
volatile uint16_t vu;
volatile int32_t vb;

uint32_t n = 0;
bool check(int16_t a, int32_t b) {
  va = a;
  vb = b;
  const int32_t got = mul16x32(va, vb);
  const int32_t want = static_cast<int32_t>(static_cast<uint32_t>(static_cast<int64_t>(va) * vb));
  vu = static_cast<uint16_t>(a);
  const int32_t gotu = mulu16x32(vu, vb);
  const int32_t wantu = static_cast<int32_t>(static_cast<uint32_t>(static_cast<uint64_t>(vu) * static_cast<uint32_t>(vb)));
  n += 2;
  if (got == want && gotu == wantu) return true;
  fprintf(chip_check::out(), "FAIL a=%d b=%ld mul16x32=%ld want %ld mulu16x32=%ld want %ld\n", a, static_cast<long>(b),
          static_cast<long>(got), static_cast<long>(want), static_cast<long>(gotu), static_cast<long>(wantu));
  return false;
}

volatile int16_t vb16;
volatile uint8_t vb8;

int16_t sat(int32_t v) { return static_cast<int16_t>(v > 32767 ? 32767 : (v < -32768 ? -32768 : v)); }

// The 16-bit helpers for one pair: b's low byte is the 8-bit operand.
bool check16(int16_t a, int16_t b) {
  va = a;
  vb16 = b;
  vb8 = static_cast<uint8_t>(b);
  const int16_t d = sub_sat16(va, vb16), s = add_sat16(va, vb16);
  const uint32_t p = mulu16x16(static_cast<uint16_t>(va), static_cast<uint16_t>(vb16));
  const uint16_t p8 = mulu16x8_lo16(static_cast<uint16_t>(va), vb8);
  const int32_t ps = mul16x16su(va, static_cast<uint16_t>(vb16));
  const int16_t h8 = mul16x8_hi16(va, vb8);
  const uint16_t hu8 = mulu16x8_hi16(static_cast<uint16_t>(va), vb8);
  int16_t w;
  const bool wrapped = synhand::sub_overflows16(va, vb16, &w);
  const int16_t want_d = sat(static_cast<int32_t>(va) - vb16), want_s = sat(static_cast<int32_t>(va) + vb16);
  const uint32_t want_p = static_cast<uint32_t>(static_cast<uint16_t>(va)) * static_cast<uint16_t>(vb16);
  const uint16_t want_p8 = static_cast<uint16_t>(static_cast<uint32_t>(static_cast<uint16_t>(va)) * vb8);
  const int32_t want_ps = static_cast<int32_t>(va) * static_cast<int32_t>(static_cast<uint16_t>(vb16));
  const int16_t want_h8 = static_cast<int16_t>((static_cast<int32_t>(va) * vb8) >> 8);
  const uint16_t want_hu8 = static_cast<uint16_t>((static_cast<uint32_t>(static_cast<uint16_t>(va)) * vb8) >> 8);
  const int32_t dd = static_cast<int32_t>(va) - vb16;
  const bool want_wrapped = dd > 32767 || dd < -32768;
  n += 8;
  if (d == want_d && s == want_s && p == want_p && p8 == want_p8 && ps == want_ps && h8 == want_h8 && hu8 == want_hu8 &&
      wrapped == want_wrapped && w == static_cast<int16_t>(static_cast<uint16_t>(dd)))
    return true;
  fprintf(chip_check::out(), "FAIL a=%d b=%d sub_sat16=%d want %d add_sat16=%d want %d mulu16x16=%lu want %lu "
          "mulu16x8_lo16=%u want %u mul16x16su=%ld want %ld mul16x8_hi16=%d want %d mulu16x8_hi16=%u want %u "
          "sub_overflows16=%d want %d\n",
          a, b, d, want_d, s, want_s, static_cast<unsigned long>(p), static_cast<unsigned long>(want_p), p8, want_p8,
          static_cast<long>(ps), static_cast<long>(want_ps), h8, want_h8, hu8, want_hu8, wrapped, want_wrapped);
  return false;
}

bool run() {
  static const int32_t edges_b[] = {0, 1, -1, 2, 255, 256, 65535, 65536, -65536, 0x7FFF, 0x8000, 0x7FFFFFFFL,
                                    -0x7FFFFFFFL - 1, 0x12345678L, -0x12345678L, 0x00FF00FFL, 0x7F7F7F7FL, 19660,
                                    655, 1L << 29, -(1L << 29), 1L << 28};
  static const int16_t edges_a[] = {0, 1, -1, 2, -2, 127, 128, -128, 255, 256, 32767, -32768, 1000, -1000, 625};
  for (int16_t a : edges_a)
    for (int32_t b : edges_b)
      if (!check(a, b)) return false;
  // every a, against a few b
  for (int32_t a = -32768; a <= 32767; a += 1)
    if (!check(static_cast<int16_t>(a), (a & 1) ? 0x7FFFFFFFL - a : 0x40000000L + a * 3)) return false;
  for (uint16_t i = 0; i < 20000; ++i) {
    const uint32_t r = next();
    if (!check(static_cast<int16_t>(r), static_cast<int32_t>(next()))) return false;
  }
  // the 16-bit helpers: the edges against each other (every overflow and its border), every a
  // against a few b, and random pairs
  static const int16_t edges16[] = {0, 1, -1, 2, -2, 64, 127, 128, -128, 255, 256, 16383, 16384, -16384, 32766, 32767,
                                    -32767, -32768, 10000, -10000, 1023};
  for (int16_t a : edges16)
    for (int16_t b : edges16)
      if (!check16(a, b)) return false;
  for (int32_t a = -32768; a <= 32767; a += 1) {
    if (!check16(static_cast<int16_t>(a), static_cast<int16_t>(32767 - (a & 0x3FFF)))) return false;
    if (!check16(static_cast<int16_t>(a), static_cast<int16_t>(-32768 + (a & 0x7F)))) return false;
  }
  for (uint16_t i = 0; i < 20000; ++i) {
    const uint32_t r = next();
    if (!check16(static_cast<int16_t>(r), static_cast<int16_t>(r >> 16))) return false;
  }
  return true;
}

}  // namespace

int main() {
  const bool passed = run();  // before n is read
  chip_check::finish(passed, n);
}
