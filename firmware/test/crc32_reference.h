// crc32_reference.h — CRC-32/ISO-HDLC a bit at a time, straight from its definition (poly
// 0x04C11DB7 reflected, init and xorout 0xFFFFFFFF): the reference the board's table-driven CRC
// is held to, natively (test_protocol.cpp) and on the chip (avr/frame_check.cpp).
#pragma once
#include <stddef.h>
#include <stdint.h>

inline uint32_t crc32_bitwise(const uint8_t* p, size_t n) {
  uint32_t c = 0xFFFFFFFFul;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320ul : c >> 1;
  }
  return ~c;
}
