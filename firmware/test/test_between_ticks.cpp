// test_between_ticks.cpp — the work between the control ticks: stream frames sent whole from
// their place in memory (Link::send_stream_framed) and the board's pass that runs them only in
// the time left before the next tick (Firmware::background).
#include "doctest_include.h"

#include <string.h>

#include <vector>

#include "core/crc32.h"
#include "core/link/frame.h"
#include "core/link/link.h"
#include "fake_hal.h"
#include "fw_bench.h"

using namespace synhand;

namespace {

// Decodes every frame in a byte stream, in order.
std::vector<test::Sent> decode_all(const std::vector<uint8_t>& bytes) {
  std::vector<test::Sent> out;
  FrameDecoder d;
  for (uint8_t b : bytes) {
    if (d.push(b) == FrameDecoder::kFrame)
      out.push_back({d.id(), d.seq(), std::vector<uint8_t>(d.payload(), d.payload() + d.payload_len())});
  }
  return out;
}

proto::Telemetry some_telemetry() {
  proto::Telemetry t;
  memset(&t, 0, sizeof t);
  t.board_time_us = 0x12003400ul;  // zero bytes too: COBS blocks of several lengths
  t.state = proto::BOARDSTATE_RUNNING;
  t.faults = 0x00010000ul;
  t.modes = 0x55;
  for (uint8_t i = 0; i < proto::kMaxDcJoints; ++i) t.position[i] = static_cast<int16_t>(i * 1000 - 3000);
  for (uint8_t i = 0; i < 4; ++i) {
    t.current[i] = static_cast<int16_t>(i * 250);
    t.pwm[i] = static_cast<int16_t>(i * 300 - 450);
    t.thermal[i] = static_cast<uint8_t>(i * 30);
  }
  return t;
}

// A link on a FakeHal and a telemetry frame to send.
struct Sender {
  FakeHal hal;
  Link link{hal};
  Link::Framed<proto::Telemetry> frame;
  uint16_t seq = 0;
  Sender() { frame.m = some_telemetry(); }
};

}  // namespace

TEST_CASE("crc32_update in two steps split anywhere is crc32 (the published check value)") {
  const uint8_t* s = reinterpret_cast<const uint8_t*>("123456789");
  REQUIRE(crc32(s, 9) == proto::kCheckValue);
  for (uint16_t a = 0; a <= 9; ++a) {
    const uint32_t c = crc32_update(crc32_update(0xFFFFFFFFul, s, a), s + a, static_cast<uint16_t>(9 - a));
    CHECK(~c == proto::kCheckValue);
  }
}

TEST_CASE_FIXTURE(Sender, "a stream frame sent from its place is byte for byte the frame encoded from its packed payload") {
  seq = 41;
  REQUIRE(link.send_stream_framed(frame, seq));
  CHECK(seq == 42);
  uint8_t payload[proto::Telemetry::kLen];
  frame.m.pack(payload);
  uint8_t whole[proto::kMaxWireFrame];
  const uint8_t n = frame_encode(whole, proto::Telemetry::kId, 41, payload, proto::Telemetry::kLen);
  REQUIRE(hal.tx.size() == n);
  CHECK(memcmp(hal.tx.data(), whole, n) == 0);
  const std::vector<test::Sent> got = decode_all(hal.tx);
  REQUIRE(got.size() == 1);
  CHECK(got[0].as<proto::Telemetry>().position[1] == -2000);
}

TEST_CASE_FIXTURE(Sender, "without room in the transmit buffer, a stream frame is dropped and counted, its seq skipped") {
  hal.tx_room = 60;  // less than the frame (49 bytes) and the reply reserve
  CHECK_FALSE(link.send_stream_framed(frame, seq));
  CHECK(hal.tx.empty());
  CHECK(link.stats().tx_dropped == 1);
  CHECK(seq == 1);  // the gap shows in the stream's seq
}

namespace {
size_t telemetry_count(const std::vector<test::Sent>& v) {
  size_t n = 0;
  for (const test::Sent& s : v) n += s.id == proto::Telemetry::kId;
  return n;
}

// The board at 500 Hz telemetry, run until the pass after a telemetry tick is next: returns the
// due time of that tick.
uint32_t to_telemetry_tick(test::BoardBench& b) {
  proto::SetTelemetry st;
  st.rate_hz = 500;
  b.send(st, 1);
  b.run(10);
  // Find the phase: the tick after which a telemetry frame appears.
  for (int k = 0; k < 4; ++k) {
    const uint32_t due = b.fw.scheduler().next_due_us();
    b.hal.now = due;
    if (telemetry_count(b.pass())) return b.fw.scheduler().next_due_us() + 1000u;  // the next telemetry tick, 2 periods on
  }
  FAIL("no telemetry tick found");
  return 0;
}

}  // namespace

TEST_CASE("telemetry goes out only in time left before the next tick: a pass that has none leaves it for the next") {
  test::BoardBench b;
  const uint32_t due = to_telemetry_tick(b);
  // A pass whose tick and command check leave 100 µs: no piece of the frame begins in it.
  b.hal.now = due;
  b.hal.clock_script = {due, due + 300, due + 600, due + 900};
  CHECK(telemetry_count(b.pass()) == 0);
  CHECK(b.hal.clock_script.empty());
  // Still none while the next tick is 90 µs away.
  b.hal.now = due + 910;
  CHECK(telemetry_count(b.pass()) == 0);
  // The next tick has the period to itself: after it, the frame goes out, with the time and the
  // state of the tick it was taken at.
  b.hal.now = due + 1000;
  const std::vector<test::Sent> after = b.pass();
  REQUIRE(telemetry_count(after) == 1);
  for (const test::Sent& s : after) {
    if (s.id == proto::Telemetry::kId) CHECK(s.as<proto::Telemetry>().board_time_us == due);
  }
  CHECK(b.fw.scheduler().stats().overruns == 0);
}

TEST_CASE("a telemetry frame that never found time is replaced by the next, and its seq is skipped") {
  test::BoardBench b;
  const uint32_t due = to_telemetry_tick(b);
  uint16_t last_seq = 0;
  for (const test::Sent& s : b.out)
    if (s.id == proto::Telemetry::kId) last_seq = s.seq;
  // Two periods whose every pass leaves less than a piece's time: the frame of the first waits.
  for (uint32_t t = due; t < due + 2000; t += 1000) {
    b.hal.now = t;
    b.hal.clock_script = {t, t + 300, t + 600, t + 900};
    CHECK(telemetry_count(b.pass()) == 0);
  }
  // The next telemetry tick takes a new snapshot; with time, that one goes out.
  b.hal.now = due + 2000;
  const std::vector<test::Sent> after = b.pass();
  REQUIRE(telemetry_count(after) == 1);
  for (const test::Sent& s : after) {
    if (s.id != proto::Telemetry::kId) continue;
    CHECK(s.as<proto::Telemetry>().board_time_us == due + 2000);
    CHECK(s.seq == static_cast<uint16_t>(last_seq + 2));  // the host sees one frame missing
  }
}

TEST_CASE("a command waits for time before the next tick, two periods at most") {
  test::BoardBench b;
  b.run(5);
  proto::GetFaults gf;
  b.send(gf, 77);
  // Every pass busy up to 100 µs before the next tick: the command is answered within two periods
  // all the same.
  bool answered = false;
  uint32_t waited_us = 0;
  for (int k = 0; k < 4 && !answered; ++k) {
    const uint32_t t = b.fw.scheduler().next_due_us();
    b.hal.now = t;
    b.hal.clock_script = {t, t + 900, t + 900, t + 900};
    for (const test::Sent& s : b.pass()) answered = answered || (s.id == proto::Faults::kId && s.seq == 77);
    if (!answered) waited_us += 1000;
  }
  CHECK(answered);
  CHECK(waited_us <= 2000);
}

TEST_CASE("an accel batch that finds no time between the ticks goes out before its next sample, whole") {
  test::BoardBench b(proto::ROLE_THUMB, 3, 4);
  proto::SetAccelStream on;
  on.on = 1;
  b.send(on, 1);
  b.run(40);  // batches flowing
  // From now on every pass is busy up to 100 µs before the next tick: no frame starts between
  // the ticks, yet no sample is lost: each full batch goes out when its next sample comes.
  std::vector<test::Sent> got;
  for (int k = 0; k < 60; ++k) {
    const uint32_t t = b.fw.scheduler().next_due_us();
    b.hal.now = t;
    b.hal.clock_script = {t, t + 300, t + 600, t + 900};
    for (const test::Sent& s : b.pass())
      if (s.id == proto::AccelBulk::kId) got.push_back(s);
  }
  REQUIRE(got.size() >= 3);  // 8 samples at 500 Hz: one batch every 16 ms
  for (size_t i = 0; i < got.size(); ++i) {
    const proto::AccelBulk a = got[i].as<proto::AccelBulk>();
    CHECK(a.count == proto::kAccelSamplesPerFrame);
    CHECK(a.overflow == 0);
    if (i) {
      const proto::AccelBulk prev = got[i - 1].as<proto::AccelBulk>();
      CHECK(static_cast<uint16_t>(got[i].seq - got[i - 1].seq) == 1);  // none skipped
      CHECK(a.t0_us - prev.t0_us == static_cast<uint32_t>(proto::kAccelSamplesPerFrame) * a.dt_us);  // no sample lost
    }
  }
}
