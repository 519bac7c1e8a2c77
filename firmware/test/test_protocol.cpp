// test_protocol.cpp — the board's framing against the golden vectors, the published CRC-32
// check value, and COBS edge cases; the link's duplicate filter and error replies.
#include "doctest_include.h"

#include "crc32_reference.h"
#include <string.h>

#include <algorithm>
#include <vector>

#include "core/app/firmware.h"
#include "core/crc32.h"
#include "core/link/cobs.h"
#include "core/link/frame.h"
#include "decoder_runs.h"
#include "fake_hal.h"
#include "generated_vectors.h"

using namespace synhand;

namespace {

struct Decoded {
  std::vector<FrameDecoder::Result> results;
  std::vector<uint8_t> id;
  std::vector<uint16_t> seq;
  std::vector<std::vector<uint8_t>> payload;
};

// What the decoder said, and the frame when it had one.
void note(Decoded& out, const FrameDecoder& d, FrameDecoder::Result r) {
  if (r == FrameDecoder::kNone) return;
  out.results.push_back(r);
  if (r == FrameDecoder::kFrame) {
    out.id.push_back(d.id());
    out.seq.push_back(d.seq());
    out.payload.emplace_back(d.payload(), d.payload() + d.payload_len());
  }
}

Decoded decode_all(const uint8_t* p, size_t n) {
  FrameDecoder d;
  Decoded out;
  for (size_t i = 0; i < n; ++i) note(out, d, d.push(p[i]));
  return out;
}

std::vector<uint8_t> frame(uint8_t id, uint16_t seq, const uint8_t* p, uint8_t n) {
  std::vector<uint8_t> w(proto::kMaxWireFrame);
  w.resize(frame_encode(w.data(), id, seq, p, n));
  return w;
}

}  // namespace


TEST_CASE("CRC-32/ISO-HDLC matches its published check value and a bit-at-a-time reference") {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK(crc32(check, 9) == 0xCBF43926u);
  CHECK(crc32(check, 9) == proto::kCheckValue);
  CHECK(crc32_bitwise(check, 9) == 0xCBF43926u);
  CHECK(crc32(check, 0) == 0);
  // Every table entry (each single byte from every register value's low byte), then runs.
  for (int b = 0; b < 256; ++b) {
    const uint8_t one = static_cast<uint8_t>(b);
    CHECK(crc32(&one, 1) == crc32_bitwise(&one, 1));
  }
  uint32_t x = 12345;
  for (int len : {2, 3, 7, 64, 117, 300, 1000}) {
    std::vector<uint8_t> in(len);
    for (auto& v : in) v = static_cast<uint8_t>((x = x * 1103515245u + 12345u) >> 16);
    CHECK(crc32(in.data(), static_cast<uint16_t>(len)) == crc32_bitwise(in.data(), in.size()));
  }
}

TEST_CASE("a frame is COBS(header | payload), the CRC-32 of those encoded bytes in 7-bit groups, 0x00") {
  uint32_t x = 99;
  for (int len : {0, 1, 2, 60, 108, 112}) {
    for (int pattern = 0; pattern < 4; ++pattern) {
      std::vector<uint8_t> p(len);
      for (int i = 0; i < len; ++i)
        p[i] = pattern == 0 ? 0 : (pattern == 1 ? 0x11 : static_cast<uint8_t>(pattern == 2 ? i % 7 : (x = x * 1103515245u + 12345u) >> 16));
      std::vector<uint8_t> raw = {proto::kProtocolVersion, 0x21, 0x34, 0x12};
      raw.insert(raw.end(), p.begin(), p.end());
      std::vector<uint8_t> enc(cobs_max_encoded(static_cast<uint16_t>(raw.size())));
      enc.resize(cobs_encode(raw.data(), static_cast<uint16_t>(raw.size()), enc.data()));
      const uint32_t crc = crc32_bitwise(enc.data(), enc.size());
      std::vector<uint8_t> want(enc);
      for (int i = 0; i < proto::kCheckLen; ++i) want.push_back(static_cast<uint8_t>(0x80u | ((crc >> (7 * i)) & 0x7Fu)));
      want.push_back(0);
      CHECK((want[want.size() - 2] & 0x70u) == 0);  // bits 32..34 do not exist
      std::vector<uint8_t> w = frame(0x21, 0x1234, p.data(), static_cast<uint8_t>(len));
      REQUIRE(w.size() == want.size());
      CHECK(std::equal(w.begin(), w.end(), want.begin()));
      CHECK(w.size() <= proto::kMaxWireFrame);
    }
  }
}

TEST_CASE("COBS round-trips zeros, runs of 254 and 255 non-zero bytes") {
  for (int len : {0, 1, 253, 254, 255, 300}) {
    for (int pattern = 0; pattern < 3; ++pattern) {
      std::vector<uint8_t> in(len);
      for (int i = 0; i < len; ++i) in[i] = pattern == 0 ? 0 : (pattern == 1 ? 0x11 : static_cast<uint8_t>(i % 7));
      std::vector<uint8_t> enc(cobs_max_encoded(len));
      const uint16_t n = cobs_encode(in.data(), len, enc.data());
      CHECK(n <= cobs_max_encoded(len));
      for (uint16_t i = 0; i < n; ++i) CHECK(enc[i] != 0);
      std::vector<uint8_t> dec(n + 1);
      const int16_t m = cobs_decode(enc.data(), n, dec.data());
      REQUIRE(m == len);
      CHECK(std::equal(in.begin(), in.end(), dec.begin()));
    }
  }
}

TEST_CASE("golden vectors: decode, re-encode and every field") {
  for (unsigned i = 0; i < golden::kVectorCount; ++i) {
    const golden::Vector& v = golden::kVectors[i];
    CAPTURE(v.name);
    Decoded d = decode_all(v.frame, v.frame_len);
    if (!v.valid) {
      REQUIRE(d.results.size() == 1);
      const FrameDecoder::Result r = d.results[0];
      if (!strcmp(v.error, "crc")) CHECK(r == FrameDecoder::kErrCrc);
      else if (!strcmp(v.error, "version")) CHECK(r == FrameDecoder::kErrVersion);
      else if (!strcmp(v.error, "short")) CHECK(r == FrameDecoder::kErrShort);
      else if (!strcmp(v.error, "too_long")) CHECK(r == FrameDecoder::kErrTooLong);
      else if (!strcmp(v.error, "cobs")) CHECK(r == FrameDecoder::kErrCobs);
      else FAIL("unknown expected error");
      continue;
    }
    REQUIRE(d.id.size() == 1);
    CHECK(d.results.back() == FrameDecoder::kFrame);
    CHECK(d.id[0] == v.id);
    CHECK(d.seq[0] == v.seq);
    REQUIRE(d.payload[0].size() == v.payload_len);
    CHECK(std::equal(d.payload[0].begin(), d.payload[0].end(), v.payload));
    CHECK(proto::payload_len(v.id) == v.payload_len);
    CHECK(golden::check_fields(i) == 0);
    if (!v.after_garbage) {
      std::vector<uint8_t> w = frame(v.id, v.seq, v.payload, v.payload_len);
      REQUIRE(w.size() == v.frame_len);
      CHECK(memcmp(w.data(), v.frame, v.frame_len) == 0);
    }
  }
}

TEST_CASE("the decoder resyncs after an over-long run and a torn frame") {
  std::vector<uint8_t> s(500, 0x55);  // no delimiter for 500 bytes
  s.push_back(0);
  const uint8_t p[2] = {1, 1};
  std::vector<uint8_t> good = frame(proto::MSG_SET_MODE, 3, p, 2);
  s.insert(s.end(), good.begin(), good.begin() + 4);  // torn: the rest never arrives
  s.push_back(0);
  s.insert(s.end(), good.begin(), good.end());
  Decoded d = decode_all(s.data(), s.size());
  REQUIRE(d.id.size() == 1);
  CHECK(d.results.front() == FrameDecoder::kErrTooLong);
  CHECK(d.seq[0] == 3);
}

namespace {

// The same stream in runs of at most `cap` bytes that stop after a delimiter, as the link reads it.
Decoded decode_in_runs(const uint8_t* p, size_t n, uint8_t cap) {
  FrameDecoder d;
  Decoded out;
  size_t i = 0;
  while (i < n) note(out, d, test::take_run(d, p, n, &i, cap));
  return out;
}

}  // namespace

TEST_CASE("frames taken in runs up to a delimiter decode as byte by byte: golden, damaged, over-long, torn") {
  std::vector<uint8_t> s;
  for (unsigned i = 0; i < golden::kVectorCount; ++i)
    s.insert(s.end(), golden::kVectors[i].frame, golden::kVectors[i].frame + golden::kVectors[i].frame_len);
  std::vector<uint8_t> damaged(golden::kVectors[3].frame, golden::kVectors[3].frame + golden::kVectors[3].frame_len);
  damaged[2] ^= 0x10;
  s.insert(s.end(), damaged.begin(), damaged.end());
  s.insert(s.end(), 300, 0x55);  // over-long: no delimiter for 300 bytes
  s.push_back(0);
  s.insert(s.end(), golden::kVectors[0].frame, golden::kVectors[0].frame + 4);  // torn
  s.push_back(0);
  s.push_back(0);  // back to back delimiters
  s.insert(s.end(), golden::kVectors[1].frame, golden::kVectors[1].frame + golden::kVectors[1].frame_len);
  const Decoded want = decode_all(s.data(), s.size());
  unsigned valid = 0;
  for (unsigned i = 0; i < golden::kVectorCount; ++i) valid += golden::kVectors[i].valid ? 1u : 0u;
  REQUIRE(want.id.size() == valid + 1);  // and the last frame after the torn one
  CHECK(std::count(want.results.begin(), want.results.end(), FrameDecoder::kErrTooLong) >= 1);
  CHECK(std::count(want.results.begin(), want.results.end(), FrameDecoder::kErrCrc) >= 2);
  for (uint8_t cap : {1, 2, 7, 31, 64, 255}) {
    CAPTURE(cap);
    const Decoded got = decode_in_runs(s.data(), s.size(), cap);
    CHECK(got.results == want.results);
    CHECK(got.id == want.id);
    CHECK(got.seq == want.seq);
    CHECK(got.payload == want.payload);
  }
}

TEST_CASE("the largest frame fits the wire budget") {
  uint8_t p[proto::kMaxPayload];
  memset(p, 0xAB, sizeof p);
  std::vector<uint8_t> w = frame(proto::MSG_ACCEL_BULK, 1, p, proto::kMaxPayload);
  CHECK(w.size() <= proto::kMaxWireFrame);
  uint8_t out[proto::kMaxWireFrame];
  CHECK(frame_encode(out, 1, 1, p, proto::kMaxPayload + 1) == 0);
}

namespace {

struct Bench {
  FakeHal hal;
  BoardInfo info{proto::ROLE_FINGERS, 4, 4, false, 0x1234};
  Firmware fw{hal, info};
  uint16_t seq = 0;
  Bench() { fw.begin(); }

  template <class M>
  void send(const M& m, uint16_t s) {
    uint8_t p[M::kLen + 1];
    m.pack(p);
    std::vector<uint8_t> w = frame(M::kId, s, p, M::kLen);
    hal.feed(w.data(), w.size());
  }
  // Runs the board for ms milliseconds and returns the frames it sent meanwhile.
  Decoded run(uint32_t ms) {
    hal.tx.clear();
    for (uint32_t i = 0; i < ms * 10; ++i) {
      hal.now += 100;
      fw.poll();
    }
    return decode_all(hal.tx.data(), hal.tx.size());
  }
  int count(const Decoded& d, uint8_t id) {
    int n = 0;
    for (uint8_t x : d.id) n += x == id;
    return n;
  }
};

}  // namespace

TEST_CASE("HELLO answers with role, version and the schema hash") {
  Bench b;
  b.send(proto::Hello(), 7);
  Decoded d = b.run(2);
  bool found = false;
  for (size_t i = 0; i < d.id.size(); ++i) {
    if (d.id[i] != proto::MSG_HELLO_REPLY) continue;
    found = true;
    proto::HelloReply r;
    r.unpack(d.payload[i].data());
    CHECK(d.seq[i] == 7);
    CHECK(r.role == proto::ROLE_FINGERS);
    CHECK(r.schema_hash == proto::kSchemaHash);
    CHECK(r.n_dc == 4);
    CHECK(r.build_id == 0x1234);
  }
  CHECK(found);
}

TEST_CASE("a retransmitted command runs once and is answered again") {
  Bench b;
  proto::ClearFaults c;
  c.mask = 0;
  b.send(c, 11);
  b.send(c, 11);  // the host did not see the first ACK
  b.send(c, 11);
  Decoded d = b.run(2);
  CHECK(b.count(d, proto::MSG_ACK) == 3);
  CHECK(b.count(d, proto::MSG_EVENT) == 1);  // faults_cleared reported once: it ran once
  CHECK(b.fw.link().stats().duplicates == 2);
}

TEST_CASE("bad length, unknown message and out-of-range values get named NACKs") {
  Bench b;
  const uint8_t junk[3] = {1, 2, 3};
  std::vector<uint8_t> w = frame(proto::MSG_SET_MODE, 1, junk, 3);
  b.hal.feed(w.data(), w.size());
  w = frame(0x7E, 2, junk, 1);
  b.hal.feed(w.data(), w.size());
  proto::SetConfig sc;
  sc.param = proto::CFG_POS_KP;
  sc.index = 0;
  sc.value = -1.0f;
  b.send(sc, 3);
  sc.value = 0.0f / 0.0f;  // NaN
  b.send(sc, 4);
  sc.param = 200;
  b.send(sc, 5);
  Decoded d = b.run(2);
  std::vector<int> errors;
  for (size_t i = 0; i < d.id.size(); ++i) {
    if (d.id[i] != proto::MSG_NACK) continue;
    proto::Nack n;
    n.unpack(d.payload[i].data());
    errors.push_back(n.error);
  }
  REQUIRE(errors.size() == 5);
  CHECK(errors[0] == proto::ERROR_BAD_LENGTH);
  CHECK(errors[1] == proto::ERROR_UNKNOWN_MESSAGE);
  CHECK(errors[2] == proto::ERROR_OUT_OF_RANGE);
  CHECK(errors[3] == proto::ERROR_OUT_OF_RANGE);
  CHECK(errors[4] == proto::ERROR_BAD_PARAM);
}

TEST_CASE("a damaged frame is counted and hinted with a bad-CRC NACK, never run") {
  Bench b;
  proto::SetTelemetry st;
  st.rate_hz = 100;
  uint8_t p[2];
  st.pack(p);
  std::vector<uint8_t> w = frame(proto::MSG_SET_TELEMETRY, 9, p, 2);
  w[3] ^= 0x40;  // inside the COBS body
  b.hal.feed(w.data(), w.size());
  Decoded d = b.run(50);
  CHECK(b.count(d, proto::MSG_TELEMETRY) == 0);
  CHECK(b.fw.link().stats().rx_crc_errors + b.fw.link().stats().rx_framing_errors == 1);
}

TEST_CASE("telemetry streams at the set rate with consecutive sequence numbers") {
  Bench b;
  proto::SetTelemetry st;
  st.rate_hz = 500;
  b.send(st, 1);
  b.run(1);
  Decoded d = b.run(1000);
  std::vector<uint16_t> seqs;
  for (size_t i = 0; i < d.id.size(); ++i)
    if (d.id[i] == proto::MSG_TELEMETRY) seqs.push_back(d.seq[i]);
  CHECK(seqs.size() >= 499);
  CHECK(seqs.size() <= 501);
  for (size_t i = 1; i < seqs.size(); ++i) CHECK(seqs[i] == static_cast<uint16_t>(seqs[i - 1] + 1));
}

TEST_CASE("host silence puts the board in its safe state, visibly") {
  Bench b;
  proto::SetMode sm;
  sm.mask = 1;
  sm.mode = proto::MODE_POSITION;
  b.send(sm, 1);
  b.run(10);
  CHECK(b.fw.state() == proto::BOARDSTATE_RUNNING);
  b.run(600);  // link_timeout defaults to 0.5 s
  CHECK(b.fw.state() == proto::BOARDSTATE_SAFE);
  CHECK((b.fw.faults_latched() & proto::FAULT_LINK_TIMEOUT) != 0);
  // Motion is refused until the host clears the fault.
  proto::SetPosition sp;
  memset(&sp, 0, sizeof sp);
  sp.mask = 1;
  b.send(sp, 2);
  Decoded d = b.run(2);
  CHECK(b.count(d, proto::MSG_NACK) == 1);
  proto::ClearFaults cf;
  cf.mask = proto::FAULT_LINK_TIMEOUT;
  b.send(cf, 3);
  b.run(2);
  CHECK(b.fw.state() == proto::BOARDSTATE_RUNNING);
}
