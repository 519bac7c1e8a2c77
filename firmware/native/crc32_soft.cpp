// crc32_soft.cpp — CRC-32/ISO-HDLC for builds without avr-libc: the board's table-driven loop
// (firmware/avr/crc32_avr.cpp) with the same table, in C; the encoder's one pass as its two.
#include "core/crc32.h"

#include "core/link/cobs.h"

namespace synhand {

namespace {
const uint32_t kTable[256] = {
#include "core/crc32_table.inc"
};
}  // namespace

uint32_t crc32(const uint8_t* data, uint16_t n) { return ~crc32_update(0xFFFFFFFFul, data, n); }

uint32_t crc32_update(uint32_t c, const uint8_t* data, uint16_t n) {
  for (const uint8_t* const end = data + n; data != end;) c = kTable[static_cast<uint8_t>(c ^ *data++)] ^ (c >> 8);
  return c;
}

uint16_t cobs_encode_crc32(const uint8_t* in, uint16_t n, uint8_t* out, uint32_t* c) {
  const uint16_t k = cobs_encode(in, n, out);
  *c = crc32_update(*c, out, k);
  return k;
}

}  // namespace synhand
