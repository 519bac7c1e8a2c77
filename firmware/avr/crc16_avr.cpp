// crc16_avr.cpp — the frame CRC byte step on the board: avr-libc's hand-written _crc_xmodem_update.
//
// It is CRC-16 with polynomial 0x1021, MSB first, no reflection; started from 0xFFFF (the
// caller's kCrc16Init) that is CRC-16/IBM-3740, the protocol's check. firmware/native/
// crc16_soft.cpp is the same algorithm for builds without avr-libc.
#include <util/crc16.h>

#include "core/crc16.h"
#include "core/link/cobs.h"

namespace synhand {

uint16_t crc16_update(uint16_t crc, uint8_t data) { return _crc_xmodem_update(crc, data); }

// flatten: the step is inlined into the loop (without it LTO keeps one out-of-line copy and
// every byte the board sends pays a call and a return, ~14 cycles).
__attribute__((flatten)) uint16_t crc16(const uint8_t* data, uint16_t n, uint16_t crc) {
  const uint8_t* const end = data + n;
  while (data != end) crc = _crc_xmodem_update(crc, *data++);
  return crc;
}

__attribute__((flatten)) uint16_t crc16_cobs_encode(const uint8_t* data, uint16_t n, uint8_t* out) {
  return cobs_encode_with_crc16([](uint16_t c, uint8_t b) { return _crc_xmodem_update(c, b); }, kCrc16Init, data, n, out);
}

}  // namespace synhand
