// fixed_point.h — saturating integer arithmetic and the tick's products (inline assembly on the
// AVR), shared by the control and safety modules.
#pragma once
#include <stdint.h>

// Per-tick functions called once per joint: inlining saves the AVR's register save/restore
// (50-70 cycles a call), which -Os would otherwise keep.
// SYNHAND_FLATTEN inlines everything a function calls into it (the tick's joint update: its
// PID, filter and torque model are called from nowhere else per tick). SYNHAND_NOINLINE keeps
// such a function out of its one caller, where the link-time optimiser would otherwise put it
// and both would run short of registers (the joint update inside the tick: 0.7 k cycles more).
#if defined(__GNUC__)
#define SYNHAND_ALWAYS_INLINE inline __attribute__((always_inline))
#define SYNHAND_FLATTEN __attribute__((flatten))
#define SYNHAND_NOINLINE __attribute__((noinline))
#if defined(__clang__)  // GCC's per-function optimisation options; clang (the fuzz build) has none
#define SYNHAND_NO_LOOP_OPT
#else
#define SYNHAND_NO_LOOP_OPT __attribute__((optimize("no-tree-loop-optimize")))
#endif
#else
#define SYNHAND_ALWAYS_INLINE inline
#define SYNHAND_FLATTEN
#define SYNHAND_NOINLINE
#define SYNHAND_NO_LOOP_OPT
#endif

namespace synhand {

inline int32_t clamp32(int32_t v, int32_t lo, int32_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

inline int16_t sat16(int32_t v) {
  return v > 32767 ? static_cast<int16_t>(32767) : (v < -32768 ? static_cast<int16_t>(-32768) : static_cast<int16_t>(v));
}

inline int32_t abs32(int32_t v) { return v < 0 ? -v : v; }

// a - b and a + b saturated to int16. On the AVR a subtraction and a branch on its overflow
// flag (4 cycles when nothing saturates): GCC's __builtin_sub_overflow compares signs instead
// (~15), and sat16(int32_t(a) - b) widens both operands and compares 32 bits (~25).
#if defined(__AVR__)
// After a 16-bit add or sub into operand r: if it overflowed (V), r becomes the limit on the side
// of the true result, which has the sign the computed one has not (-32768 or 32767).
#define SYNHAND_SAT16_ON_OVERFLOW(r)                                                       \
  "brvc 1f\n\t"                                                                            \
  "bst  %B[" r "], 7\n\t" "clr  %A[" r "]\n\t" "clr  %B[" r "]\n\t" "brts 2f\n\t"          \
  "sec\n\t" "ror  %B[" r "]\n\t" "rjmp 1f\n\t"                            /* -32768 */ \
  "2:\n\t" "com  %A[" r "]\n\t" "com  %B[" r "]\n\t" "lsr  %B[" r "]\n\t" /* 32767 */  \
  "1:\n\t"
#endif
SYNHAND_ALWAYS_INLINE int16_t sub_sat16(int16_t a, int16_t b) {
#if defined(__AVR__)
  __asm__("sub  %A[r], %A[b]\n\t" "sbc  %B[r], %B[b]\n\t" SYNHAND_SAT16_ON_OVERFLOW("r")
          : [r] "+r"(a)
          : [b] "r"(b));
  return a;
#else
  const int32_t r = static_cast<int32_t>(a) - b;
  return r > 32767 ? static_cast<int16_t>(32767) : (r < -32768 ? static_cast<int16_t>(-32768) : static_cast<int16_t>(r));
#endif
}
SYNHAND_ALWAYS_INLINE int16_t add_sat16(int16_t a, int16_t b) {
#if defined(__AVR__)
  __asm__("add  %A[r], %A[b]\n\t" "adc  %B[r], %B[b]\n\t" SYNHAND_SAT16_ON_OVERFLOW("r")
          : [r] "+r"(a)
          : [b] "r"(b));
  return a;
#else
  const int32_t r = static_cast<int32_t>(a) + b;
  return r > 32767 ? static_cast<int16_t>(32767) : (r < -32768 ? static_cast<int16_t>(-32768) : static_cast<int16_t>(r));
#endif
}

// a - b in 16 bits, and whether it wrapped (the AVR's overflow flag; GCC's
// __builtin_sub_overflow compares signs there instead).
SYNHAND_ALWAYS_INLINE bool sub_overflows16(int16_t a, int16_t b, int16_t* r) {
#if defined(__AVR__)
  uint8_t v;
  __asm__("clr  %[v]\n\t" "sub  %A[r], %A[b]\n\t" "sbc  %B[r], %B[b]\n\t" "brvc 1f\n\t" "inc  %[v]\n\t" "1:\n\t"
          : [r] "+r"(a), [v] "=&r"(v)
          : [b] "r"(b));
  *r = a;
  return v != 0;
#else
  const int32_t d = static_cast<int32_t>(a) - b;
  *r = static_cast<int16_t>(static_cast<uint16_t>(static_cast<uint32_t>(d)));
  return d > 32767 || d < -32768;
#endif
}

#if defined(__AVR__)
// r = floor(a · b / 256) for 16-bit a and 8-bit b: the low byte's product contributes its high
// byte, the high byte's (by `hi_mul`: mul unsigned, mulsu signed) all of its 16 bits.
#define SYNHAND_MUL16X8_HI16(hi_mul)                                       \
  "mul   %A[a], %[b]\n\t" "mov   %A[r], r1\n\t" "clr   %B[r]\n\t"          \
  hi_mul " %B[a], %[b]\n\t" "add   %A[r], r0\n\t" "adc   %B[r], r1\n\t"    \
  "clr   __zero_reg__\n\t"
#endif

// floor(a · b / 256) for an unsigned 8-bit b: two MULs on the AVR (a ·(2^(8-s)) / 256 is a >> s
// exactly, without the shift's loop).
SYNHAND_ALWAYS_INLINE int16_t mul16x8_hi16(int16_t a, uint8_t b) {
#if defined(__AVR__)
  int16_t r;
  __asm__(SYNHAND_MUL16X8_HI16("mulsu")  // a's high byte signed
          : [r] "=&r"(r)
          : [a] "a"(a), [b] "a"(b)  // mulsu takes r16..r23
          : "r0");
  return r;
#else
  return static_cast<int16_t>((static_cast<int32_t>(a) * b) >> 8);  // arithmetic: floor
#endif
}

// a · b for a signed 16-bit a and an unsigned 16-bit b, all 32 bits: four MULs inline on the
// AVR, where GCC calls __mulhisi3 (~40 cycles with its fixed registers).
SYNHAND_ALWAYS_INLINE int32_t mul16x16su(int16_t a, uint16_t b) {
#if defined(__AVR__)
  uint32_t r;
  uint8_t z;
  __asm__("mul   %A[a], %A[b]\n\t" "movw  %A[r], r0\n\t"
          "mulsu %B[a], %B[b]\n\t" "movw  %C[r], r0\n\t"
          "clr   %[z]\n\t"
          "mul   %A[a], %B[b]\n\t" "add   %B[r], r0\n\t" "adc   %C[r], r1\n\t" "adc   %D[r], %[z]\n\t"
          // a's signed high byte times b's low byte: the product's sign extends into the top
          // byte (mulsu leaves it in C), then it adds in
          "mulsu %B[a], %A[b]\n\t" "sbc   %D[r], %[z]\n\t"
          "add   %B[r], r0\n\t" "adc   %C[r], r1\n\t" "adc   %D[r], %[z]\n\t"
          "clr   __zero_reg__\n\t"
          : [r] "=&r"(r), [z] "=&r"(z)
          : [a] "a"(a), [b] "a"(b)
          : "r0");
  return static_cast<int32_t>(r);
#else
  return static_cast<int32_t>(a) * static_cast<int32_t>(b);
#endif
}

// floor(a · b / 256) for unsigned a and b, a < 2^16, b <= 255: a >> s exactly with b = 2^(8-s).
SYNHAND_ALWAYS_INLINE uint16_t mulu16x8_hi16(uint16_t a, uint8_t b) {
#if defined(__AVR__)
  uint16_t r;
  __asm__(SYNHAND_MUL16X8_HI16("mul")
          : [r] "=&r"(r)
          : [a] "r"(a), [b] "r"(b)
          : "r0");
  return r;
#else
  return static_cast<uint16_t>((static_cast<uint32_t>(a) * b) >> 8);
#endif
}

// a · b (mod 2^16) for an 8-bit b: two MULs on the AVR, where -Os makes a product by a
// constant power of two (adc · 64) a shift loop.
SYNHAND_ALWAYS_INLINE uint16_t mulu16x8_lo16(uint16_t a, uint8_t b) {
#if defined(__AVR__)
  uint16_t r;
  __asm__("mul  %A[a], %[b]\n\t" "movw %A[r], r0\n\t"
          "mul  %B[a], %[b]\n\t" "add  %B[r], r0\n\t"
          "clr  __zero_reg__\n\t"
          : [r] "=&r"(r)
          : [a] "r"(a), [b] "r"(b)
          : "r0");
  return r;
#else
  return static_cast<uint16_t>(a * static_cast<uint16_t>(b));
#endif
}

// a · b (mod 2^32) for a 16-bit a. On the AVR a library call costs more than its multiplies:
// its operands and result sit in fixed registers (the caller moves them there and spills what
// it kept in the call-clobbered ones). Inline, the seven 8x8 MULs of the low 32 bits of the
// product go wherever the register allocator likes; a signed a is the unsigned product less
// b·2^16. (GCC's own 16x32 call it would otherwise choose only while it can still see the
// 16-bit operand: once range analysis proves a 32-bit value fits, it multiplies 32x32.)
// tests/avr/test_asm_on_chip_avr.py checks both against the compiler's 64-bit product on the chip.
#if defined(__AVR__)
#define SYNHAND_MUL16X32_LO32(r, a, b, z)                            \
  "mul  %A[" a "], %A[" b "]\n\t" "mov %A[" r "], r0\n\t" "mov %B[" r "], r1\n\t" \
  "mul  %A[" a "], %C[" b "]\n\t" "mov %C[" r "], r0\n\t" "mov %D[" r "], r1\n\t" \
  "mul  %B[" a "], %B[" b "]\n\t" "add %C[" r "], r0\n\t" "adc %D[" r "], r1\n\t" \
  "clr  %[" z "]\n\t"                                                          \
  "mul  %A[" a "], %B[" b "]\n\t" "add %B[" r "], r0\n\t" "adc %C[" r "], r1\n\t" \
  "adc  %D[" r "], %[" z "]\n\t"                                               \
  "mul  %B[" a "], %A[" b "]\n\t" "add %B[" r "], r0\n\t" "adc %C[" r "], r1\n\t" \
  "adc  %D[" r "], %[" z "]\n\t"                                               \
  "mul  %A[" a "], %D[" b "]\n\t" "add %D[" r "], r0\n\t"                      \
  "mul  %B[" a "], %C[" b "]\n\t" "add %D[" r "], r0\n\t"                      \
  "clr  __zero_reg__\n\t"
#endif

SYNHAND_ALWAYS_INLINE int32_t mul16x32(int16_t a, int32_t b) {
#if defined(__AVR__)
  uint32_t r;
  uint8_t z;
  __asm__(SYNHAND_MUL16X32_LO32("r", "a", "b", "z")
          "sbrs %B[a], 7\n\t"
          "rjmp 1f\n\t"
          "sub  %C[r], %A[b]\n\t"
          "sbc  %D[r], %B[b]\n\t"
          "1:\n\t"
          : [r] "=&r"(r), [z] "=&r"(z)
          : [a] "r"(a), [b] "r"(b)
          : "r0");
  return static_cast<int32_t>(r);
#else
  return static_cast<int32_t>(static_cast<uint32_t>(static_cast<int32_t>(a)) * static_cast<uint32_t>(b));
#endif
}

// a · b (mod 2^32) for an unsigned 16-bit a.
SYNHAND_ALWAYS_INLINE int32_t mulu16x32(uint16_t a, int32_t b) {
#if defined(__AVR__)
  uint32_t r;
  uint8_t z;
  __asm__(SYNHAND_MUL16X32_LO32("r", "a", "b", "z")
          : [r] "=&r"(r), [z] "=&r"(z)
          : [a] "r"(a), [b] "r"(b)
          : "r0");
  return static_cast<int32_t>(r);
#else
  return static_cast<int32_t>(static_cast<uint32_t>(a) * static_cast<uint32_t>(b));
#endif
}

// a · b for unsigned 16-bit operands, all 32 bits: four MULs inline on the AVR (its library
// call would fix the registers, as for mul16x32).
SYNHAND_ALWAYS_INLINE uint32_t mulu16x16(uint16_t a, uint16_t b) {
#if defined(__AVR__)
  uint32_t r;
  uint8_t z;
  __asm__("mul  %A[a], %A[b]\n\t" "movw %A[r], r0\n\t"
          "mul  %B[a], %B[b]\n\t" "movw %C[r], r0\n\t"
          "clr  %[z]\n\t"
          "mul  %A[a], %B[b]\n\t" "add %B[r], r0\n\t" "adc %C[r], r1\n\t" "adc %D[r], %[z]\n\t"
          "mul  %B[a], %A[b]\n\t" "add %B[r], r0\n\t" "adc %C[r], r1\n\t" "adc %D[r], %[z]\n\t"
          "clr  __zero_reg__\n\t"
          : [r] "=&r"(r), [z] "=&r"(z)
          : [a] "r"(a), [b] "r"(b)
          : "r0");
  return r;
#else
  return static_cast<uint32_t>(a) * b;
#endif
}

// v · n for the catch-up counts 0..4 of a late tick: additions, where a 32x8 product is a
// library call (~60 cycles on the AVR, with its operands moved into fixed registers).
inline int32_t mul_small(int32_t v, uint8_t n) {
  int32_t r = 0;
  while (n--) r += v;
  return r;
}

// Whole periods in dt (1 on every normal tick), capped at cap <= 4: dt rounded to whole
// periods, counted rather than divided (a late tick covers a few periods; a division costs the
// AVR ~200 cycles, on exactly the ticks that are already late). In 16 bits while they hold
// nom/2 + 4·nom (periods up to 14 ms; the control period is 1 ms).
inline uint8_t periods_in(uint16_t dt_us, uint16_t nom_us, uint8_t cap) {
  if (dt_us == nom_us) return 1;
  uint8_t n = 0;
  if (nom_us <= 14000u) {
    uint16_t edge = static_cast<uint16_t>(nom_us / 2);
    while (n < cap && dt_us >= edge) {
      ++n;
      edge = static_cast<uint16_t>(edge + nom_us);
    }
  } else {
    uint32_t edge = nom_us / 2;
    while (n < cap && dt_us >= edge) {
      ++n;
      edge += nom_us;
    }
  }
  return n;
}

// Rounds a float to the nearest int32 and saturates, for converting a config value once.
// x / n for the catch-up counts 1..4 of a late tick, without the AVR's ~200-cycle division
// (rounds towards zero like the division; 21846/65536 is 1/3 to within 2^-16).
inline int16_t div_small(int16_t x, uint8_t n) {
  switch (n) {
    case 0:
    case 1: return x;
    case 2: return static_cast<int16_t>(x / 2);
    case 4: return static_cast<int16_t>(x / 4);
    case 3: {
      const int32_t q = (static_cast<int32_t>(x < 0 ? -x : x) * 21846L) >> 16;
      return static_cast<int16_t>(x < 0 ? -q : q);
    }
    default: return static_cast<int16_t>(x / n);
  }
}

inline int32_t round_sat32(float v, int32_t lo, int32_t hi) {
  if (v != v) return lo;  // NaN from a corrupt config: the lower bound, never outside the bounds
  if (v <= static_cast<float>(lo)) return lo;
  if (v >= static_cast<float>(hi)) return hi;
  return static_cast<int32_t>(v < 0.0f ? v - 0.5f : v + 0.5f);
}

// Divides a Q16 value by 2^16 rounding to nearest (arithmetic shifts alone round down).
inline int32_t round_q16(int32_t v) { return (v + 0x8000L) >> 16; }

}  // namespace synhand
