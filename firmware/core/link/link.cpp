// link.cpp — duplicate filter, bad-frame accounting and the transmit path of the link.
#include "core/link/link.h"

namespace synhand {

const Link::Seen* Link::find(uint16_t seq, uint8_t id) const {
  for (uint8_t i = 0; i < proto::kDedupWindow; ++i) {
    if (dedup_[i].valid && dedup_[i].seq == seq && dedup_[i].id == id) return &dedup_[i];
  }
  return 0;
}

void Link::remember(uint16_t seq, uint8_t id, uint32_t check, uint8_t error, uint8_t detail) {
  Seen& s = dedup_[dedup_next_];
  s.check = check;
  s.seq = seq;
  s.id = id;
  s.error = error;
  s.detail = detail;
  s.valid = true;
  dedup_next_ = static_cast<uint8_t>((dedup_next_ + 1) % proto::kDedupWindow);
}

void Link::on_bad_frame(FrameDecoder::Result r) {
  if (r == FrameDecoder::kErrCrc) {
    ++stats_.rx_crc_errors;
    // A hint to the host that its frame was damaged; it retransmits on its own timeout
    // anyway, since neither the id nor the seq of a damaged frame can be trusted.
    send_nack(rx_.seq(), 0, proto::ERROR_BAD_CRC, 0);
  } else if (r == FrameDecoder::kErrVersion) {
    ++stats_.rx_framing_errors;
    send_nack(rx_.seq(), rx_.id(), proto::ERROR_BAD_VERSION, proto::kProtocolVersion);
  } else {
    ++stats_.rx_framing_errors;
  }
}

void Link::send_ack(uint16_t seq, uint8_t msg, uint8_t state) {
  proto::Ack a;
  a.msg = msg;
  a.state = state;
  send_reply(seq, a);
}

void Link::send_nack(uint16_t seq, uint8_t msg, uint8_t error, uint8_t detail) {
  proto::Nack n;
  n.msg = msg;
  n.error = error;
  n.detail = detail;
  send_reply(seq, n);
}

uint8_t* Link::claim(uint8_t len, uint16_t reserve) { return hal_.serial_tx_claim(frame_max_wire(len), reserve); }

bool Link::send(uint8_t id, uint16_t seq, uint8_t* raw, uint8_t len, bool is_reply) {
  const uint16_t reserve = is_reply ? 0 : kReplyReserve;
  // Where the longest frame of this length fits with the reserve behind it, the frame is
  // encoded and checked straight into the transmit buffer (no copy); the exact length decides
  // only when it is close.
  if (uint8_t* out = claim(len, reserve)) {
    hal_.serial_tx_commit(frame_encode_raw(out, id, seq, raw, len));
    return true;
  }
  return send_copied(id, seq, raw, len, reserve);
}

__attribute__((noinline)) bool Link::send_copied(uint8_t id, uint16_t seq, uint8_t* raw, uint8_t len, uint16_t reserve) {
  // Out of line: its frame-sized buffer on the stack would cost every send a stack frame.
  uint8_t wire[proto::kMaxWireFrame];
  const uint8_t n = frame_encode_raw(wire, id, seq, raw, len);
  if (hal_.serial_tx_free() < static_cast<uint16_t>(n + reserve)) {
    ++stats_.tx_dropped;
    return false;
  }
  hal_.serial_write(wire, n);
  return true;
}

}  // namespace synhand
