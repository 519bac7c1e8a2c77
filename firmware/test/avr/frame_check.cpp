// frame_check.cpp — the AVR-only assembly of the frame path checked on the chip (under simavr):
// frame_put_check against the check's definition, crc32 against a bitwise CRC-32 and the
// published check value, and cobs_encode_crc32 (COBS and
// the CRC in one pass, firmware/avr/crc32_avr.cpp) against cobs_encode followed by
// crc32_update over its output, on inputs of every length to 300 bytes with zeros from none to
// all, and runs of 254 non-zero bytes. Prints "PASS <n>" or the first failure on USART0, then
// sleeps. Built and run by tests/avr/test_asm_on_chip_avr.py.
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "../crc32_reference.h"
#include "chip_check.h"
#include "core/crc32.h"
#include "core/link/cobs.h"
#include "core/link/frame.h"

namespace {

chip_check::XorShift32 next(0x2468ACE1u);

const uint16_t kMax = 520;
uint8_t in[kMax];
uint8_t want[kMax + kMax / 254 + 2];
uint8_t got[sizeof want + 8];
uint32_t n_checked = 0;

bool check(uint16_t n, uint32_t seed) {
  const uint16_t k = synhand::cobs_encode(in, n, want);
  const uint32_t want_crc = synhand::crc32_update(seed, want, k);
  memset(got, 0xA5, sizeof got);
  uint32_t c = seed;
  const uint16_t kg = synhand::cobs_encode_crc32(in, n, got, &c);
  ++n_checked;
  if (kg == k && c == want_crc && memcmp(got, want, k) == 0 && got[k] == 0xA5) return true;
  fprintf(chip_check::out(), "FAIL cobs_encode_crc32 n=%u len %u want %u crc %08lx want %08lx\n", n, kg, k,
          static_cast<unsigned long>(c), static_cast<unsigned long>(want_crc));
  return false;
}

// The check's five 7-bit groups, bit 7 set in each, as docs/protocol.md defines them.
bool check_groups(uint32_t crc) {
  uint8_t want_g[5], got_g[6];
  for (uint8_t i = 0; i < 5; ++i) want_g[i] = static_cast<uint8_t>(0x80u | ((crc >> (7 * i)) & 0x7Fu));
  got_g[5] = 0xA5;
  synhand::frame_put_check(got_g, crc);
  ++n_checked;
  if (memcmp(got_g, want_g, 5) == 0 && got_g[5] == 0xA5) return true;
  fprintf(chip_check::out(), "FAIL frame_put_check %08lx\n", static_cast<unsigned long>(crc));
  return false;
}

bool run() {
  static const uint32_t kEdges[] = {0, 0xFFFFFFFFul, 0x80808080ul, 0x7F7F7F7Ful, 0x01020408ul, 0xCBF43926ul};
  for (uint32_t c : kEdges)
    if (!check_groups(c)) return false;
  for (uint16_t i = 0; i < 2000; ++i)
    if (!check_groups(next())) return false;
  static const uint8_t kCheck[] = "123456789";
  if (synhand::crc32(kCheck, 9) != 0xCBF43926ul) {
    fprintf(chip_check::out(), "FAIL crc32 check value\n");
    return false;
  }
  // crc32 against the bitwise definition, every length to 300
  for (uint16_t n = 0; n <= 300; ++n) {
    for (uint16_t i = 0; i < n; ++i) in[i] = static_cast<uint8_t>(next());
    ++n_checked;
    if (synhand::crc32(in, n) != crc32_bitwise(in, n)) {
      fprintf(chip_check::out(), "FAIL crc32 n=%u\n", n);
      return false;
    }
  }
  // every length to 300, zeros one byte in 2^z (z = 0: all zero; 9: none)
  for (uint8_t z = 0; z <= 9; ++z) {
    for (uint16_t n = 0; n <= 300; ++n) {
      for (uint16_t i = 0; i < n; ++i) {
        uint8_t b = static_cast<uint8_t>(next());
        if (z == 0 || (z < 9 && (next() & ((1u << z) - 1u)) == 0)) b = 0;
        else if (b == 0) b = 0x5A;
        in[i] = b;
      }
      if (!check(n, next())) return false;
    }
  }
  // runs of 254 and around it, alone, between zeros and at the ends
  static const uint16_t lens[] = {253, 254, 255, 256, 507, 508, 509, 510, 520};
  for (uint16_t L : lens) {
    for (uint8_t form = 0; form < 4; ++form) {
      for (uint16_t i = 0; i < L; ++i) in[i] = static_cast<uint8_t>(1 + i % 255);
      if (form == 1) in[0] = 0;
      if (form == 2) in[L - 1] = 0;
      if (form == 3) in[L / 2] = 0;
      if (!check(L, 0xFFFFFFFFul)) return false;
    }
  }
  return true;
}

}  // namespace

int main() {
  const bool passed = run();  // before n_checked is read
  chip_check::finish(passed, n_checked);
}
