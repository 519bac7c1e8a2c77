// crc16.h — the frame check of the serial protocol: CRC-16/IBM-3740 (a.k.a. CCITT-FALSE):
// width 16, poly 0x1021, init 0xFFFF, not reflected, xorout 0, check("123456789") = 0x29B1.
// The byte step is provided per platform: avr-libc's _crc_xmodem_update on the board,
// a portable loop elsewhere.
#pragma once
#include <stdint.h>

namespace synhand {

static const uint16_t kCrc16Init = 0xFFFFu;

uint16_t crc16_update(uint16_t crc, uint8_t data);

// The whole run, defined next to the byte step so that the step inlines into the loop.
uint16_t crc16(const uint8_t* data, uint16_t n, uint16_t crc = kCrc16Init);

// The body of a frame in one pass: COBS(data[0..n) | CRC-16 of them, little-endian) into out
// (cobs_max_encoded(n + 2) bytes, no delimiter); returns the encoded length. One pass instead
// of a CRC pass and a COBS pass: the board sends every telemetry byte through it.
uint16_t crc16_cobs_encode(const uint8_t* data, uint16_t n, uint8_t* out);

}  // namespace synhand
