// frame.cpp — frame encoder and the resyncing frame decoder.
#include "core/link/frame.h"

#include <string.h>

#include "core/crc16.h"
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
  raw[0] = proto::kProtocolVersion;
  raw[1] = id;
  raw[2] = static_cast<uint8_t>(seq);
  raw[3] = static_cast<uint8_t>(seq >> 8);
  const uint16_t enc = crc16_cobs_encode(raw, static_cast<uint16_t>(proto::kHeaderLen + len), out);
  out[enc] = 0;
  return static_cast<uint8_t>(enc + 1);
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
  // A delimiter: judge what came before it.
  const uint8_t n = n_;
  const bool overflow = overflow_;
  n_ = 0;
  overflow_ = false;
  if (overflow) return kErrTooLong;
  if (n == 0) return kNone;  // back-to-back delimiters are allowed (used to flush a link)
  const int16_t raw = cobs_decode(buf_, n, buf_);
  if (raw < 0) return kErrCobs;
  if (raw < proto::kHeaderLen + proto::kCrcLen) return kErrShort;
  if (raw > proto::kMaxRawFrame) return kErrTooLong;
  const uint8_t body = static_cast<uint8_t>(raw - proto::kCrcLen);
  const uint16_t want = static_cast<uint16_t>(buf_[body] | (buf_[body + 1] << 8));
  len_ = static_cast<uint8_t>(body - proto::kHeaderLen);
  if (crc16(buf_, body) != want) return kErrCrc;
  if (buf_[0] != proto::kProtocolVersion) return kErrVersion;
  return kFrame;
}

}  // namespace synhand
