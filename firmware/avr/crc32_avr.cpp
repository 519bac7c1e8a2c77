// crc32_avr.cpp — CRC-32/ISO-HDLC on the board, and the frame encoder that runs it while it
// COBS-encodes. A byte at a time through a 256-entry table held in RAM (1 KB of the 8 KB, copied
// from flash at start-up with the rest of .data): ld takes 2 cycles where lpm from flash takes 3,
// four times a byte. The byte step is written in assembly, 19 cycles: the index times 4 by one
// hardware multiply, then four ld with post-increment, each table byte xored into the register
// shifted by one byte (the shift is only a renaming of the four register bytes, so no moves). In
// C, GCC 5 spent 36 cycles on it (a 16-bit index shifted twice, the table address added for every
// load, the shift by 8 as moves). A 16-entry nibble table would save the RAM but take two lookups
// and two 4-bit shifts of 32 bits (loops on this core) a byte. firmware/native/crc32_soft.cpp is
// the same in C over the same table.
#include "core/crc32.h"

#include "core/link/cobs.h"

namespace synhand {

namespace {
const uint32_t kTable[256] = {
#include "core/crc32_table.inc"
};
}  // namespace

// c = kTable[(c ^ b) & 0xFF] ^ (c >> 8), little-endian table entries:
//   c0' = T0 ^ c1, c1' = T1 ^ c2, c2' = T2 ^ c3, c3' = T3.
// b is clobbered, so are r0, r1 (the product) and Z.
#define SYNHAND_CRC32_STEP(b)                 \
  "eor  " b ", %A[c]\n\t"                     \
  "mul  " b ", %[four]\n\t"                   \
  "movw r30, r0\n\t"                          \
  "subi r30, lo8(-(%[tab]))\n\t"              \
  "sbci r31, hi8(-(%[tab]))\n\t"              \
  "ld   %A[c], Z+\n\t"                        \
  "eor  %A[c], %B[c]\n\t"                     \
  "ld   %B[c], Z+\n\t"                        \
  "eor  %B[c], %C[c]\n\t"                     \
  "ld   %C[c], Z+\n\t"                        \
  "eor  %C[c], %D[c]\n\t"                     \
  "ld   %D[c], Z\n\t"

uint32_t crc32(const uint8_t* data, uint16_t n) { return ~crc32_update(0xFFFFFFFFul, data, n); }

uint32_t crc32_update(uint32_t c, const uint8_t* data, uint16_t n) {
  if (n == 0) return c;
  const uint8_t four = 4;
  __asm__ __volatile__(
      "1:\n\t"
      "ld   __tmp_reg__, X+\n\t"
      SYNHAND_CRC32_STEP("__tmp_reg__")
      "sbiw %[n], 1\n\t"
      "brne 1b\n\t"
      "clr  __zero_reg__\n\t"              // mul left the product's high byte in r1
      : [c] "+r"(c), [n] "+w"(n), [p] "+x"(data)
      : [four] "r"(four), [tab] "i"(kTable)
      : "r30", "r31", "memory");
  return c;
}

// cobs_encode's output (core/link/cobs.cpp, Cheshire & Baker) with the CRC register run over it
// on the way, in one pass. A block's length is counted first (7 cycles a byte: ld, a test for
// zero, the count), so its code byte, which the wire carries before the block, goes through the
// CRC first; then each byte is copied and stepped (24 cycles), about 40 cycles a block besides
// (30 for the empty block of a zero after a zero).
// Two passes, COBS and then the CRC over its output, took 13 + 27 a byte and 20 a block. A frame
// is shorter than 254 bytes (proto::kMaxRawFrame), so no block ends for its length alone: the
// encoder counts in 8 bits and leaves longer inputs to the two passes.
uint16_t cobs_encode_crc32(const uint8_t* in, uint16_t n, uint8_t* out, uint32_t* crc) {
  if (n >= 254) {
    const uint16_t k = cobs_encode(in, n, out);
    *crc = crc32_update(*crc, out, k);
    return k;
  }
  uint32_t c = *crc;
  uint8_t* o = out;
  uint8_t left = static_cast<uint8_t>(n);
  uint8_t m, cnt, t;
  const uint8_t four = 4;
  __asm__ __volatile__(
      "movw r28, %[o]\n\t"                  // Y writes the output (X reads, Z looks up)
      "0:\n\t"                             // a block
      "tst  %[left]\n\t"
      "brne 8f\n\t"
      "rjmp 6f\n\t"                        // (branches reach 64 words: the steps are longer)
      "8:\n\t"
      "ld   %[t], X\n\t"
      "tst  %[t]\n\t"
      "brne 9f\n\t"
      "rjmp 5f\n\t"
      "9:\n\t"
      "movw r30, %[p]\n\t"                 // its run of non-zero bytes, counted from its second
      "adiw r30, 1\n\t"
      "mov  %[cnt], %[left]\n\t"
      "dec  %[cnt]\n\t"
      "breq 2f\n\t"
      "1:\n\t"
      "ld   %[t], Z+\n\t"
      "tst  %[t]\n\t"
      "breq 2f\n\t"
      "dec  %[cnt]\n\t"
      "brne 1b\n\t"
      "2:\n\t"
      "mov  %[m], %[left]\n\t"
      "sub  %[m], %[cnt]\n\t"              // the run: what was left less what follows it
      "mov  %[left], %[cnt]\n\t"           // what follows it: its zero first, if any
      "mov  %[t], %[m]\n\t"
      "inc  %[t]\n\t"                      // its code byte
      "st   Y+, %[t]\n\t"
      SYNHAND_CRC32_STEP("%[t]")
      "3:\n\t"                             // the run, copied and stepped
      "ld   %[t], X+\n\t"
      "st   Y+, %[t]\n\t"
      SYNHAND_CRC32_STEP("%[t]")
      "dec  %[m]\n\t"
      "brne 3b\n\t"
      "tst  %[left]\n\t"                   // the input ended with the run
      "brne 4f\n\t"
      "rjmp 7f\n\t"
      "4:\n\t"
      "adiw %[p], 1\n\t"                   // the zero: it ends the block, the wire never has it
      "dec  %[left]\n\t"
      "rjmp 0b\n\t"
      "5:\n\t"                             // a zero first: an empty block, code 1
      "ldi  %[t], 1\n\t"
      "st   Y+, %[t]\n\t"
      SYNHAND_CRC32_STEP("%[t]")
      "rjmp 4b\n\t"
      "6:\n\t"                             // no input left: the last block, empty (the input
      "ldi  %[t], 1\n\t"                   // was empty or ended with a zero)
      "st   Y+, %[t]\n\t"
      SYNHAND_CRC32_STEP("%[t]")
      "7:\n\t"
      "clr  __zero_reg__\n\t"
      "movw %[o], r28\n\t"
      : [c] "+r"(c), [left] "+r"(left), [p] "+x"(in), [o] "+r"(o), [m] "=&r"(m), [cnt] "=&r"(cnt), [t] "=&d"(t)
      : [four] "r"(four), [tab] "i"(kTable)
      : "r28", "r29", "r30", "r31", "memory");
  *crc = c;
  return static_cast<uint16_t>(o - out);
}

#undef SYNHAND_CRC32_STEP

}  // namespace synhand
