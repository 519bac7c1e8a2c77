// frame.h — the protocol's frame layer: COBS(header | payload), the CRC-32 of those encoded
// bytes in kCheckLen bytes of 7 bits (least significant group first, bit 7 set: never 0x00),
// then 0x00. The header is version u8, msg_id u8, seq u16 (little-endian). The check covers
// what is on the wire, so a flipped bit anywhere in a frame, COBS code bytes included, meets
// the CRC (docs/protocol.md, "Frames"). A byte-at-a-time decoder that resyncs at the next
// delimiter after garbage, a torn frame or an over-long one.
#pragma once
#include <stdint.h>
#include "core/generated/protocol.h"
#include "core/link/cobs.h"

namespace synhand {

// Encodes one frame into out (which must hold proto::kMaxWireFrame bytes), delimiter
// included; returns its length on the wire, or 0 when len exceeds the maximum payload.
uint8_t frame_encode(uint8_t* out, uint8_t id, uint16_t seq, const uint8_t* payload, uint8_t len);

// The same, for a payload already in place: raw holds proto::kHeaderLen + len bytes with the
// payload at raw + proto::kHeaderLen; the header is written in front of it. What the board's
// senders use: the message is packed once, where the frame needs it.
uint8_t frame_encode_raw(uint8_t* out, uint8_t id, uint16_t seq, uint8_t* raw, uint8_t len);

// The most bytes a frame with len payload bytes takes on the wire (COBS worst case, check,
// delimiter).
// cobs_max_encoded without its division (~100 cycles on the AVR): header and payload are at
// most 4 + 255 bytes, so n / 254 is 0 or 1.
inline uint16_t frame_max_wire(uint8_t len) {
  const uint16_t n = static_cast<uint16_t>(proto::kHeaderLen + len);
  return static_cast<uint16_t>(n + (n >= 254u ? 1u : 0u) + 1u + proto::kCheckLen + 1u);
}

// The check bytes of a CRC: kCheckLen bytes of 7 bits, least significant first, bit 7 set.
// Cut from the CRC's four bytes with 8-bit shifts by constants (a 32-bit shift by 7 is a 7-pass
// loop on the AVR, ~240 cycles for the five groups).
inline void frame_put_check(uint8_t* out, uint32_t crc) {
  static_assert(proto::kCheckLen == 5, "five groups of 7 bits hold the CRC-32");
#if defined(__AVR__)
  // The same groups by byte moves and single-bit shifts through the carry, 33 cycles, where
  // GCC 5 promoted each group's shifts to 16 bits (about 110).
  uint8_t t, u;
  __asm__ __volatile__(
      "mov  %[t], %A[c]\n\t"
      "ori  %[t], 0x80\n\t"
      "st   Z+, %[t]\n\t"                 // bits 0..6
      "mov  %[t], %A[c]\n\t"
      "mov  %[u], %B[c]\n\t"
      "lsl  %[t]\n\t"
      "rol  %[u]\n\t"
      "ori  %[u], 0x80\n\t"
      "st   Z+, %[u]\n\t"                 // 7..13
      "mov  %[t], %B[c]\n\t"
      "mov  %[u], %C[c]\n\t"
      "lsl  %[t]\n\t"
      "rol  %[u]\n\t"
      "lsl  %[t]\n\t"
      "rol  %[u]\n\t"
      "ori  %[u], 0x80\n\t"
      "st   Z+, %[u]\n\t"                 // 14..20
      "mov  %[t], %C[c]\n\t"
      "mov  %[u], %D[c]\n\t"
      "lsl  %[t]\n\t"
      "rol  %[u]\n\t"
      "lsl  %[t]\n\t"
      "rol  %[u]\n\t"
      "lsl  %[t]\n\t"
      "rol  %[u]\n\t"
      "ori  %[u], 0x80\n\t"
      "st   Z+, %[u]\n\t"                 // 21..27
      "mov  %[t], %D[c]\n\t"
      "swap %[t]\n\t"
      "andi %[t], 0x0F\n\t"
      "ori  %[t], 0x80\n\t"
      "st   Z, %[t]\n\t"                  // 28..31
      : [t] "=&d"(t), [u] "=&d"(u), "+z"(out)
      : [c] "r"(crc)
      : "memory");
#else
  const uint8_t b0 = static_cast<uint8_t>(crc), b1 = static_cast<uint8_t>(crc >> 8);
  const uint8_t b2 = static_cast<uint8_t>(crc >> 16), b3 = static_cast<uint8_t>(crc >> 24);
  out[0] = static_cast<uint8_t>(0x80u | (b0 & 0x7Fu));                      // bits 0..6
  out[1] = static_cast<uint8_t>(0x80u | ((b0 >> 7) | (b1 << 1)));           // 7..13
  out[2] = static_cast<uint8_t>(0x80u | ((b1 >> 6) | (b2 << 2)));           // 14..20
  out[3] = static_cast<uint8_t>(0x80u | ((b2 >> 5) | (b3 << 3)));           // 21..27
  out[4] = static_cast<uint8_t>(0x80u | (b3 >> 4));                         // 28..31
#endif
}

class FrameDecoder {
 public:
  enum Result : uint8_t {
    kNone = 0,      // need more bytes
    kFrame,         // a valid frame is ready: id(), seq(), payload()
    kErrCobs,       // not valid COBS, under a valid check (a bad encoder)
    kErrTooLong,    // longer than the largest frame; dropped up to the next delimiter
    kErrShort,      // shorter than the check, or than the header
    kErrCrc,        // check bytes malformed or CRC mismatch; id()/seq() are an untrusted guess
    kErrVersion,    // another protocol version
  };

  FrameDecoder() : n_(0), overflow_(false), len_(0), crc_(0) {}

  Result push(uint8_t byte);

  // The same, for a run of bytes written in place by a reader that stops after a delimiter
  // (Hal::serial_read_frame): room() is where they go and how many fit (0: push the next byte
  // instead, which handles an over-long frame), took(n) judges them; only their last may be 0.
  uint8_t* room(uint8_t* fit) {
    *fit = static_cast<uint8_t>(sizeof buf_ - 1 - n_);
    return buf_ + n_;
  }
  Result took(uint8_t n) {
    n_ = static_cast<uint8_t>(n_ + n);
    if (buf_[n_ - 1] != 0) return kNone;
    --n_;  // the delimiter is not the frame's
    return end_frame();
  }

  uint8_t id() const { return buf_[1]; }
  uint16_t seq() const { return static_cast<uint16_t>(buf_[2] | (buf_[3] << 8)); }
  const uint8_t* payload() const { return buf_ + proto::kHeaderLen; }
  uint8_t payload_len() const { return len_; }
  // The received frame's CRC-32 (over its encoded bytes, header and payload): two frames with
  // the same id and seq but different payloads differ here, which the link's duplicate filter
  // uses to tell a retransmission from a reused seq.
  uint32_t check() const { return crc_; }

 private:
  Result end_frame();  // at a delimiter: judges the n_ bytes before it

  uint8_t buf_[proto::kMaxWireFrame];
  uint8_t n_;
  bool overflow_;
  uint8_t len_;
  uint32_t crc_;
};

}  // namespace synhand
