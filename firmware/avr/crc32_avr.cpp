// crc32_avr.cpp — CRC-32/ISO-HDLC on the board: a byte at a time through a 256-entry table in
// flash (1 KB of PROGMEM, read with lpm). The byte step is written in assembly, 27 cycles: the
// index times 4 by one hardware multiply, then four lpm with post-increment, each table byte
// xored into the register shifted by one byte (the shift is only a renaming of the four register
// bytes, so no moves). In C, GCC 5 spent 36 cycles on it (a 16-bit index shifted twice, the
// table address added for every lpm, the shift by 8 as moves). A 16-entry nibble table would save
// 960 bytes of flash but take two lookups and two 4-bit shifts of 32 bits (loops on this core) per
// byte. firmware/native/crc32_soft.cpp is the same step in C over the same table.
#include <avr/pgmspace.h>

#include "core/crc32.h"

namespace synhand {

namespace {
// lpm reaches the first 64 KB of flash: PROGMEM data is linked there, right after the vectors.
const uint32_t kTable[256] PROGMEM = {
#include "core/crc32_table.inc"
};
}  // namespace

uint32_t crc32(const uint8_t* data, uint16_t n) { return ~crc32_update(0xFFFFFFFFul, data, n); }

uint32_t crc32_update(uint32_t c, const uint8_t* data, uint16_t n) {
  if (n == 0) return c;
  const uint8_t four = 4;
  // c = kTable[(c ^ b) & 0xFF] ^ (c >> 8), little-endian table entries:
  //   c0' = T0 ^ c1, c1' = T1 ^ c2, c2' = T2 ^ c3, c3' = T3.
  __asm__ __volatile__(
      "1:\n\t"
      "ld   __tmp_reg__, X+\n\t"
      "eor  __tmp_reg__, %A[c]\n\t"
      "mul  __tmp_reg__, %[four]\n\t"      // r1:r0 = 4 · index
      "movw r30, r0\n\t"
      "subi r30, lo8(-(%[tab]))\n\t"
      "sbci r31, hi8(-(%[tab]))\n\t"
      "lpm  %A[c], Z+\n\t"
      "eor  %A[c], %B[c]\n\t"
      "lpm  %B[c], Z+\n\t"
      "eor  %B[c], %C[c]\n\t"
      "lpm  %C[c], Z+\n\t"
      "eor  %C[c], %D[c]\n\t"
      "lpm  %D[c], Z\n\t"
      "sbiw %[n], 1\n\t"
      "brne 1b\n\t"
      "clr  __zero_reg__\n\t"              // mul left the product's high byte in r1
      : [c] "+r"(c), [n] "+w"(n), [p] "+x"(data)
      : [four] "r"(four), [tab] "i"(kTable)
      : "r30", "r31", "memory");
  return c;
}

}  // namespace synhand
