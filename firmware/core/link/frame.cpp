// frame.cpp — frame encoder and the resyncing frame decoder.
#include "core/link/frame.h"

#include <string.h>

#include "core/crc32.h"
#include "core/link/cobs.h"

namespace synhand {

uint8_t frame_encode(uint8_t* out, uint8_t id, uint16_t seq, const uint8_t* payload, uint8_t len) {
  if (len > proto::kMaxPayload) return 0;
  uint8_t raw[proto::kMaxRawFrame];
  if (len) memcpy(raw + proto::kHeaderLen, payload, len);
  return frame_encode_raw(out, id, seq, raw, len);
}

uint8_t frame_encode_raw(uint8_t* out, uint8_t id, uint16_t seq, uint8_t* raw, uint8_t len) {
  if (len > proto::kMaxPayload) return 0;
  static_assert(proto::kMaxRawFrame < 254, "a frame is one COBS run long at most (cobs_encode_crc32's one pass)");
  raw[0] = proto::kProtocolVersion;
  raw[1] = id;
  raw[2] = static_cast<uint8_t>(seq);
  raw[3] = static_cast<uint8_t>(seq >> 8);
  // One pass: COBS, and the CRC over its output (the bytes the wire carries) as it is written.
  uint32_t c = 0xFFFFFFFFul;
  const uint16_t enc = cobs_encode_crc32(raw, static_cast<uint16_t>(proto::kHeaderLen + len), out, &c);
  frame_put_check(out + enc, ~c);
  out[enc + proto::kCheckLen] = 0;
  return static_cast<uint8_t>(enc + proto::kCheckLen + 1);
}

FrameDecoder::Result FrameDecoder::push(uint8_t byte) {
  if (byte != 0) {
    if (n_ >= sizeof buf_ - 1) {
      overflow_ = true;  // keep swallowing until the delimiter
      return kNone;
    }
    buf_[n_++] = byte;
    return kNone;
  }
  return end_frame();
}

FrameDecoder::Result FrameDecoder::end_frame() {
  // A delimiter: judge what came before it.
  const uint8_t n = n_;
  const bool overflow = overflow_;
  n_ = 0;
  overflow_ = false;
  if (overflow) return kErrTooLong;
  if (n == 0) return kNone;  // back-to-back delimiters are allowed (used to flush a link)
  if (n < proto::kCheckLen) return kErrShort;
  // The check first, on the bytes as they came: every byte with bit 7, no spare bits in the
  // last (bits 32..34), and the CRC-32 of the encoded bytes before it.
  const uint8_t body = static_cast<uint8_t>(n - proto::kCheckLen);
  const uint8_t* const c = buf_ + body;
  bool marked = (c[proto::kCheckLen - 1] & 0xF0u) == 0x80u;
  uint32_t want = c[proto::kCheckLen - 1] & 0x0Fu;
  for (uint8_t i = proto::kCheckLen - 1; i-- > 0;) {
    marked = marked && (c[i] & 0x80u);
    want = (want << 7) | (c[i] & 0x7Fu);
  }
  if (!marked || crc32(buf_, body) != want) {
    // Refused. The header is decoded all the same (as far as it goes) for the seq that the
    // NACK bad_crc echoes: a guess the host may use as a hint, never trusted.
    if (cobs_decode(buf_, body, buf_) < proto::kHeaderLen) memset(buf_, 0, proto::kHeaderLen);
    len_ = 0;
    return kErrCrc;
  }
  // Only now, under a good check, are the bytes COBS-decoded (in place) and judged.
  crc_ = want;
  const int16_t raw = cobs_decode(buf_, body, buf_);
  if (raw < 0) return kErrCobs;
  if (raw < proto::kHeaderLen) return kErrShort;
  if (raw > proto::kMaxRawFrame) return kErrTooLong;
  len_ = static_cast<uint8_t>(raw - proto::kHeaderLen);
  if (buf_[0] != proto::kProtocolVersion) return kErrVersion;
  return kFrame;
}

}  // namespace synhand
