// crc32.h — the frame check of the serial protocol: CRC-32/ISO-HDLC (zlib's crc32): width 32,
// poly 0x04C11DB7 reflected (0xEDB88320), init 0xFFFFFFFF, xorout 0xFFFFFFFF,
// check("123456789") = 0xCBF43926 (proto::kCheckValue). It runs over the COBS-encoded bytes of
// a frame, so it protects exactly what is on the wire (core/link/frame.h). Table driven, a
// byte at a time, with the table of core/crc32_table.inc in RAM: in assembly on the board
// (firmware/avr/crc32_avr.cpp), in C elsewhere (firmware/native/crc32_soft.cpp).
#pragma once
#include <stdint.h>

namespace synhand {

// The CRC-32 of data[0..n), init and final xor included.
uint32_t crc32(const uint8_t* data, uint16_t n);

// The same in steps: the register after data[0..n) from the register c before it, with no init
// and no final xor. crc32(d, a + b) == ~crc32_update(crc32_update(0xFFFFFFFF, d, a), d + a, b).
uint32_t crc32_update(uint32_t c, const uint8_t* data, uint16_t n);

// cobs_encode(in, n, out) (core/link/cobs.h) with the register run over what it writes: returns
// the encoded length k, and *c becomes crc32_update(*c, out, k). One pass on the board.
uint16_t cobs_encode_crc32(const uint8_t* in, uint16_t n, uint8_t* out, uint32_t* c);

}  // namespace synhand
