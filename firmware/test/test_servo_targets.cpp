// test_servo_targets.cpp — the servos' targets leave telemetry for a stream of their own: sent
// after open_session, set_telemetry and a set_position that sets a servo, ahead of any telemetry
// frame sent after those, and once every servo_targets_period_ms while telemetry runs; never on
// a board without servos.
#include "doctest_include.h"

#include <string.h>

#include "fw_bench.h"

using namespace synhand;
using test::BoardBench;
using test::Sent;

namespace {

proto::SetTelemetry telemetry_at(uint16_t hz) {
  proto::SetTelemetry t;
  t.rate_hz = hz;
  return t;
}

proto::SetPosition servo_target(uint8_t servo, int16_t target) {
  proto::SetPosition p;
  memset(&p, 0, sizeof p);
  p.mask = static_cast<uint8_t>(1u << (proto::kMaxDcJoints + servo));
  p.target[proto::kMaxDcJoints + servo] = target;
  return p;
}

// ms of board time with the host's heartbeat every 50 ms (the link stays up); the frames sent.
std::vector<Sent> run_talking(BoardBench& b, uint32_t ms) {
  std::vector<Sent> all;
  proto::Heartbeat hb;
  hb.host_time_us = 0;
  for (uint32_t t = 0; t < ms; t += 50) {
    b.send(hb, 0);
    const std::vector<Sent> s = b.run(50);
    all.insert(all.end(), s.begin(), s.end());
  }
  return all;
}

std::vector<proto::ServoTargets> targets_in(const std::vector<Sent>& v) {
  std::vector<proto::ServoTargets> r;
  for (const Sent& s : BoardBench::only(v, proto::MSG_SERVO_TARGETS)) r.push_back(s.as<proto::ServoTargets>());
  return r;
}

// The index of the first frame with this id in v, or v.size().
size_t first_of(const std::vector<Sent>& v, uint8_t id) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i].id == id) return i;
  return v.size();
}

}  // namespace

TEST_CASE("a set_position of a servo sends its new target within the millisecond, ahead of telemetry") {
  BoardBench b;
  b.send(telemetry_at(1000), 1);
  b.run(5);
  b.send(servo_target(2, 12345), 7);
  const std::vector<Sent> sent = b.run(1);
  const size_t ack = first_of(sent, proto::MSG_ACK);
  REQUIRE(ack < sent.size());
  const std::vector<Sent> after(sent.begin() + static_cast<long>(ack), sent.end());
  const size_t echo = first_of(after, proto::MSG_SERVO_TARGETS);
  REQUIRE(echo < after.size());
  CHECK(echo < first_of(after, proto::MSG_TELEMETRY));  // none after the ACK before it
  const proto::ServoTargets t = after[echo].as<proto::ServoTargets>();
  CHECK(t.target[0] == 0);
  CHECK(t.target[1] == 0);
  CHECK(t.target[2] == 12345);
  CHECK(t.target[3] == 0);

  // DC targets alone change no servo: nothing sent for them.
  proto::SetPosition dc;
  memset(&dc, 0, sizeof dc);
  dc.mask = 0x01;
  b.send(dc, 8);
  CHECK(targets_in(b.run(2)).empty());
}

TEST_CASE("set_telemetry sends the targets ahead of the first frame, then once a period while it runs") {
  BoardBench b;
  b.send(servo_target(0, -5000), 1);
  b.run(2);
  b.send(telemetry_at(250), 2);
  const std::vector<Sent> first = b.run(10);
  const size_t echo = first_of(first, proto::MSG_SERVO_TARGETS);
  REQUIRE(echo < first.size());
  CHECK(echo < first_of(first, proto::MSG_TELEMETRY));
  CHECK(first[echo].as<proto::ServoTargets>().target[0] == -5000);

  const uint32_t period = proto::kServoTargetsPeriodMs;
  const std::vector<proto::ServoTargets> later = targets_in(run_talking(b, 5 * period));
  CHECK(later.size() >= 4);
  CHECK(later.size() <= 6);
  for (const proto::ServoTargets& t : later) CHECK(t.target[0] == -5000);

  // Telemetry off: no more repeats (the host asks for nothing it does not read).
  b.send(telemetry_at(0), 3);
  b.run(2);
  CHECK(targets_in(run_talking(b, 3 * period)).empty());
}

TEST_CASE("a new host session gets the targets right after its reply") {
  BoardBench b;
  b.send(servo_target(3, 777), 1);
  b.run(2);
  proto::OpenSession o;
  o.session_id = 0x5A5A;
  b.send(o, 2);
  const std::vector<Sent> sent = b.run(2);
  const size_t reply = first_of(sent, proto::MSG_SESSION);
  const size_t echo = first_of(sent, proto::MSG_SERVO_TARGETS);
  REQUIRE(reply < sent.size());
  REQUIRE(echo < sent.size());
  CHECK(reply < echo);
  CHECK(sent[echo].as<proto::ServoTargets>().target[3] == 777);
}

TEST_CASE("servo targets the transmit buffer had no room for go out once it has, not a period later") {
  BoardBench b;
  b.send(telemetry_at(250), 1);
  b.run(5);
  b.hal.tx_room = 45;  // room for a reply, not for a stream frame and the replies' reserve
  b.send(servo_target(1, 2222), 2);
  const std::vector<Sent> full = b.run(5);
  CHECK(BoardBench::reply(full, 2).id == proto::MSG_ACK);
  CHECK(targets_in(full).empty());
  b.hal.tx_room = 512;
  const std::vector<Sent> later = b.run(2);
  const std::vector<proto::ServoTargets> got = targets_in(later);
  REQUIRE(got.size() == 1);
  CHECK(got[0].target[1] == 2222);
  CHECK(first_of(later, proto::MSG_SERVO_TARGETS) < first_of(later, proto::MSG_TELEMETRY));
}

TEST_CASE("a board without servos sends no servo targets") {
  BoardBench b(proto::ROLE_THUMB, 3, 0);
  b.send(telemetry_at(250), 1);
  const std::vector<Sent> sent = run_talking(b, 2 * proto::kServoTargetsPeriodMs);
  CHECK(!BoardBench::only(sent, proto::MSG_TELEMETRY).empty());
  CHECK(targets_in(sent).empty());
}
