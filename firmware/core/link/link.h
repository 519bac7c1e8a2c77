// link.h — the board's end of the serial protocol: receives frames, filters retransmitted
// commands so that each runs exactly once (a retransmission is the same id, seq and CRC; the same
// id and seq with another CRC is a reused seq, refused; a new host session forgets them all),
// dispatches them to the application, and sends replies and stream frames. Nothing here waits for the transmit buffer: a stream frame is
// sent only while room for replies remains behind it, and a reply that still does not fit is
// dropped and counted, to be answered again from the duplicate filter when the host retries.
#pragma once
#include <stdint.h>

#include "core/generated/protocol.h"
#include "core/hal.h"
#include "core/link/frame.h"

namespace synhand {

struct LinkStats {
  uint32_t rx_frames;
  uint16_t rx_crc_errors;
  uint16_t rx_framing_errors;
  uint16_t rx_overflows;
  uint16_t duplicates;
  uint16_t tx_dropped;
  uint32_t commands_run;      // state-changing commands carried out (each once)
  uint32_t commands_refused;  // state-changing commands refused with a NACK (each once)
};

class Link {
 public:
  // Bytes of transmit buffer kept free for replies when deciding whether a stream frame fits.
  static const uint8_t kReplyReserve = 40;

  explicit Link(Hal& hal)
      : hal_(hal), last_rx_us_(0), rx_seen_(false), dedup_next_(0) {
    stats_ = LinkStats();
    for (uint8_t i = 0; i < proto::kDedupWindow; ++i) dedup_[i].valid = false;
  }

  // Drains the receive buffer, running each valid command through ctx (see proto::dispatch).
  // ctx.frame_received(now_us) sees every valid frame before it is handled, so the link
  // watchdog knows the host is back before the frame's command runs. Returns true when at
  // least one valid frame arrived. With one_frame, it returns after the first frame handled
  // (what follows stays in the receive buffer for the next call): a caller that must bound
  // the time a call takes.
  template <class Ctx>
  bool poll(Ctx& ctx, uint32_t now_us, uint8_t max_bytes = 255, bool one_frame = false) {
    bool got = false;
    uint8_t left = max_bytes;
    while (left) {
      // A run of bytes up to a delimiter straight into the decoder's buffer; byte by byte only
      // where it has no room (an over-long frame, which push() swallows to its delimiter).
      FrameDecoder::Result r;
      uint8_t fit;
      uint8_t* dst = rx_.room(&fit);
      if (fit) {
        const uint8_t n = hal_.serial_read_frame(dst, fit < left ? fit : left);
        if (n == 0) break;
        left = static_cast<uint8_t>(left - n);
        r = rx_.took(n);
      } else {
        const int16_t c = hal_.serial_read();
        if (c < 0) break;
        --left;
        r = rx_.push(static_cast<uint8_t>(c));
      }
      if (r == FrameDecoder::kNone) continue;
      if (r != FrameDecoder::kFrame) {
        on_bad_frame(r);
        continue;
      }
      got = true;
      hal_.trace(HAL_TRACE_COMMAND_BEGIN);
      ++stats_.rx_frames;
      last_rx_us_ = now_us;
      rx_seen_ = true;
      ctx.frame_received(now_us);
      handle(ctx, rx_.id(), rx_.seq(), rx_.payload(), rx_.payload_len());
      hal_.trace(HAL_TRACE_COMMAND_END);
      if (one_frame) break;
    }
    return got;
  }

  void send_ack(uint16_t seq, uint8_t msg, uint8_t state);
  void send_nack(uint16_t seq, uint8_t msg, uint8_t error, uint8_t detail);
  template <class M>
  void send_reply(uint16_t seq, const M& m) {
    uint8_t raw[proto::kHeaderLen + M::kLen];
    m.pack(raw + proto::kHeaderLen);
    send(M::kId, seq, raw, M::kLen, true);
  }
  // Sends a stream frame with the stream's own counter; returns false (and counts a drop)
  // when the transmit buffer cannot take it now. The counter advances either way, so the
  // host sees the gap.
  template <class M>
  bool send_stream(const M& m, uint16_t& counter) {
    uint8_t raw[proto::kHeaderLen + M::kLen];
    m.pack(raw + proto::kHeaderLen);
    return send(M::kId, counter++, raw, M::kLen, false);
  }

  // A stream message behind room for the frame header, filled in place by the sender. Where
  // the message's memory image is its wire image (no padding, little-endian: the AVR), the frame
  // is encoded straight from it, with no pack() copy (~660 cycles for a telemetry frame).
  template <class M>
  struct Framed {
    uint8_t head[proto::kHeaderLen];
    M m;
  };
  template <class M>
  static constexpr bool wire_layout() {
    return sizeof(Framed<M>) == proto::kHeaderLen + M::kLen && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
  }

  // The same frame sent whole, encoded and checked in one pass (frame_encode_raw), as
  // send_stream does: a telemetry frame costs about 2.7 k cycles on the board, an accel_bulk
  // frame up to 5 k (the caller sends it where that fits between the ticks).
  template <class M>
  bool send_stream_framed(Framed<M>& f, uint16_t& counter) {
    if (wire_layout<M>()) return send(M::kId, counter++, reinterpret_cast<uint8_t*>(&f), M::kLen, false);
    return send_stream(f.m, counter);
  }

  // A new host session: none of the commands remembered are retransmissions of its commands.
  void forget_commands() {
    for (uint8_t i = 0; i < proto::kDedupWindow; ++i) dedup_[i].valid = false;
  }

  uint32_t last_rx_us() const { return last_rx_us_; }
  bool rx_seen() const { return rx_seen_; }
  const LinkStats& stats() const { return stats_; }
  void count_rx_overflow(uint16_t n) { stats_.rx_overflows = static_cast<uint16_t>(stats_.rx_overflows + n); }

 private:
  struct Seen {
    uint32_t check;  // the frame's check value: tells a retransmission from a reused seq
    uint16_t seq;
    uint8_t id;
    uint8_t error;
    uint8_t detail;  // the NACK detail, answered again to a retransmission
    bool valid;
  };

  template <class Ctx>
  void handle(Ctx& ctx, uint8_t id, uint16_t seq, const uint8_t* p, uint8_t len) {
    const bool once = id < 0x80 && !proto::is_idempotent(id) && proto::payload_len(id) != 0xFF;
    if (once) {
      const Seen* s = find(seq, id);
      if (s && s->check == rx_.check()) {  // a retransmission: answer as before, do not run it again
        ++stats_.duplicates;
        if (s->error == proto::ERROR_NONE) ctx.send_ack(seq, id);
        else send_nack(seq, id, s->error, s->detail);
        return;
      }
      if (s) {  // the seq of a remembered command with another payload: the host's mistake
        ++stats_.commands_refused;
        send_nack(seq, id, proto::ERROR_SEQ_REUSED, 0);
        return;
      }
    }
    ctx.set_nack_detail(0);
    const uint8_t e = proto::dispatch(ctx, id, seq, p, len);
    if (e == proto::ERROR_BAD_LENGTH) ctx.set_nack_detail(proto::payload_len(id));  // what it should be
    if (e != proto::ERROR_NONE) send_nack(seq, id, e, ctx.nack_detail());
    if (once) {
      if (e == proto::ERROR_NONE) ++stats_.commands_run;
      else ++stats_.commands_refused;
      remember(seq, id, rx_.check(), e, e == proto::ERROR_NONE ? 0 : ctx.nack_detail());
    }
  }

  const Seen* find(uint16_t seq, uint8_t id) const;
  void remember(uint16_t seq, uint8_t id, uint32_t check, uint8_t error, uint8_t detail);
  void on_bad_frame(FrameDecoder::Result r);
  // raw: the packed payload at raw + kHeaderLen, with room for the header and the CRC around it.
  bool send(uint8_t id, uint16_t seq, uint8_t* raw, uint8_t len, bool is_reply);
  bool send_copied(uint8_t id, uint16_t seq, uint8_t* raw, uint8_t len, uint16_t reserve);
  // Room in the transmit buffer for the longest frame of len payload bytes, in place, with
  // `reserve` bytes free behind it; nullptr when there is not, or the HAL has no such room.
  uint8_t* claim(uint8_t len, uint16_t reserve);

  Hal& hal_;
  FrameDecoder rx_;
  LinkStats stats_;
  uint32_t last_rx_us_;
  bool rx_seen_;
  Seen dedup_[proto::kDedupWindow];
  uint8_t dedup_next_;
};

}  // namespace synhand
