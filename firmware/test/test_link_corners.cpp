// test_link_corners.cpp — the protocol's corner cases on a whole board application: clearing a
// link timeout with the first frame after it, what a replayed command answers, what the counters
// count, seq reuse, and the faults a reboot leaves.
#include "doctest_include.h"

#include "fw_bench.h"

using namespace synhand;
using test::BoardBench;
using test::Sent;

namespace {

proto::ClearFaults clear_mask(uint32_t mask) {
  proto::ClearFaults c;
  c.mask = mask;
  return c;
}

proto::SetMode set_mode(uint8_t mask, uint8_t mode) {
  proto::SetMode m;
  m.mask = mask;
  m.mode = mode;
  return m;
}

// The board was commanded, then the host fell silent: safe state, link_timeout latched.
void timed_out(BoardBench& b) {
  b.send(set_mode(1, proto::MODE_POSITION), 1);
  b.run(5);
  b.fall_silent();
  REQUIRE(b.fw.state() == proto::BOARDSTATE_SAFE);
  REQUIRE((b.fw.faults_latched() & proto::FAULT_LINK_TIMEOUT) != 0);
}

// After a clear of link_timeout: running, the fault neither latched nor active, and it stays so
// while the host keeps talking.
void check_cleared(BoardBench& b, const std::vector<Sent>& sent, uint16_t clear_seq) {
  const Sent r = BoardBench::reply(sent, clear_seq);
  REQUIRE(r.id == proto::MSG_ACK);
  CHECK(r.as<proto::Ack>().state == proto::BOARDSTATE_RUNNING);
  CHECK(b.fw.state() == proto::BOARDSTATE_RUNNING);
  CHECK((b.fw.faults_latched() & proto::FAULT_LINK_TIMEOUT) == 0);
  CHECK((b.fw.faults_active() & proto::FAULT_LINK_TIMEOUT) == 0);
  // "link restored" comes before "faults cleared": the clear found the link already back.
  const std::vector<uint8_t> ev = BoardBench::events(sent);
  size_t restored = ev.size(), cleared = ev.size();
  for (size_t i = 0; i < ev.size(); ++i) {
    if (ev[i] == proto::EVENTCODE_LINK_RESTORED && restored == ev.size()) restored = i;
    if (ev[i] == proto::EVENTCODE_FAULTS_CLEARED && cleared == ev.size()) cleared = i;
  }
  REQUIRE(restored < ev.size());
  REQUIRE(cleared < ev.size());
  CHECK(restored < cleared);
  proto::Heartbeat hb;
  hb.host_time_us = 0;
  for (int i = 0; i < 5; ++i) {
    b.send(hb, 0);
    b.run(20);
  }
  CHECK((b.fw.faults_latched() & proto::FAULT_LINK_TIMEOUT) == 0);
  CHECK(b.fw.state() == proto::BOARDSTATE_RUNNING);
}

}  // namespace

TEST_CASE("clear_faults as the first frame after a link timeout clears it") {
  BoardBench b;
  timed_out(b);
  b.send(clear_mask(proto::FAULT_LINK_TIMEOUT), 2);
  check_cleared(b, b.run(3), 2);
}

TEST_CASE("clear_faults right behind a HELLO after a link timeout clears it") {
  BoardBench b;
  timed_out(b);
  b.send(proto::Hello(), 2);
  b.send(clear_mask(0xFFFFFFFFul), 3);  // in the same poll of the receive buffer as the HELLO
  const std::vector<Sent> sent = b.run(3);
  CHECK(BoardBench::reply(sent, 2).id == proto::MSG_HELLO_REPLY);
  check_cleared(b, sent, 3);
}

TEST_CASE("a link timeout is reported until the host clears it, even after the link is back") {
  BoardBench b;
  timed_out(b);
  b.send(proto::Hello(), 2);
  b.run(20);
  CHECK(b.fw.state() == proto::BOARDSTATE_SAFE);
  CHECK((b.fw.faults_latched() & proto::FAULT_LINK_TIMEOUT) != 0);
  CHECK((b.fw.faults_active() & proto::FAULT_LINK_TIMEOUT) == 0);
  b.send(set_mode(1, proto::MODE_POSITION), 3);
  const Sent r = BoardBench::reply(b.run(2), 3);
  REQUIRE(r.id == proto::MSG_NACK);
  CHECK(r.as<proto::Nack>().error == proto::ERROR_FAULTED);
}

namespace {

proto::SetConfig set_config(uint8_t param, uint8_t index, float value) {
  proto::SetConfig c;
  c.param = param;
  c.index = index;
  c.value = value;
  return c;
}

proto::Nack nack_of(const std::vector<Sent>& sent, uint16_t seq) {
  const Sent r = BoardBench::reply(sent, seq);
  REQUIRE(r.id == proto::MSG_NACK);
  return r.as<proto::Nack>();
}

}  // namespace

TEST_CASE("a retransmitted refused command is answered with its original NACK detail") {
  BoardBench b;
  b.send(set_config(99, 0, 1.0f), 5);  // no parameter 99
  const proto::Nack first = nack_of(b.run(2), 5);
  CHECK(first.error == proto::ERROR_BAD_PARAM);
  CHECK(first.detail == 99);
  b.send(set_config(99, 0, 1.0f), 5);  // the host did not see the NACK
  const proto::Nack again = nack_of(b.run(2), 5);
  CHECK(again.error == proto::ERROR_BAD_PARAM);
  CHECK(again.detail == 99);
  CHECK(b.fw.link().stats().duplicates == 1);

  proto::SetTorque t;
  memset(&t, 0, sizeof t);
  t.mask = 0x02;
  t.torque[1] = 30000;  // beyond the stall torque, on joint 1
  b.send(t, 6);
  CHECK(nack_of(b.run(2), 6).detail == 1);
  b.send(t, 6);
  const proto::Nack replay = nack_of(b.run(2), 6);
  CHECK(replay.error == proto::ERROR_OUT_OF_RANGE);
  CHECK(replay.detail == 1);
}

TEST_CASE("commands_run counts what was carried out, commands_refused what was refused") {
  BoardBench b;
  const LinkStats& s = b.fw.link().stats();
  b.send(set_config(proto::CFG_POS_KP, 0, -1.0f), 1);  // out of range: refused
  b.send(set_config(proto::CFG_POS_KP, 0, -1.0f), 1);  // its retransmission
  b.send(set_config(proto::CFG_POS_KP, 0, 10.0f), 2);  // carried out
  b.send(set_config(proto::CFG_POS_KP, 0, 10.0f), 2);  // its retransmission
  b.send(proto::GetFaults(), 3);                       // a query: neither
  b.run(3);
  CHECK(s.commands_run == 1);
  CHECK(s.commands_refused == 1);
  CHECK(s.duplicates == 2);
  proto::Stats r;
  memset(&r, 0, sizeof r);
  REQUIRE(b.fw.on(proto::GetStats(), r) == proto::ERROR_NONE);
  CHECK(r.commands_run == 1);
  CHECK(r.commands_refused == 1);
}

TEST_CASE("a seq reused for another payload of the same command is refused, never a stale ACK") {
  BoardBench b;
  b.send(set_config(proto::CFG_POS_KP, 0, 100.0f), 7);
  CHECK(BoardBench::reply(b.run(2), 7).id == proto::MSG_ACK);
  b.send(set_config(proto::CFG_POS_KP, 0, 200.0f), 7);  // same seq, same command, another value
  const proto::Nack n = nack_of(b.run(2), 7);
  CHECK(n.error == proto::ERROR_SEQ_REUSED);
  CHECK(n.msg == proto::MSG_SET_CONFIG);
  CHECK(b.fw.config().pos_kp[0] == 100.0f);
  CHECK(b.fw.link().stats().commands_refused == 1);
  // The true retransmission is still answered from memory, and the new value goes through with
  // a fresh seq.
  b.send(set_config(proto::CFG_POS_KP, 0, 100.0f), 7);
  CHECK(BoardBench::reply(b.run(2), 7).id == proto::MSG_ACK);
  b.send(set_config(proto::CFG_POS_KP, 0, 200.0f), 8);
  CHECK(BoardBench::reply(b.run(2), 8).id == proto::MSG_ACK);
  CHECK(b.fw.config().pos_kp[0] == 200.0f);
  CHECK(b.fw.link().stats().commands_run == 2);
}

TEST_CASE("a commanded reboot leaves no fault; a watchdog reset latches watchdog_reset, clearable") {
  BoardBench rebooted(proto::ROLE_FINGERS, 4, 4, HAL_RESET_REBOOT);
  CHECK((rebooted.fw.faults_latched() & proto::FAULT_WATCHDOG_RESET) == 0);
  CHECK(rebooted.fw.state() == proto::BOARDSTATE_RUNNING);

  BoardBench hung(proto::ROLE_FINGERS, 4, 4, HAL_RESET_WATCHDOG);
  CHECK((hung.fw.faults_latched() & proto::FAULT_WATCHDOG_RESET) != 0);
  CHECK((hung.fw.faults_active() & proto::FAULT_WATCHDOG_RESET) == 0);  // a record, not a present cause
  CHECK(hung.fw.state() == proto::BOARDSTATE_RUNNING);
  hung.send(clear_mask(proto::FAULT_WATCHDOG_RESET), 1);
  hung.run(2);
  CHECK((hung.fw.faults_latched() & proto::FAULT_WATCHDOG_RESET) == 0);
}

TEST_CASE("after a reboot's ACK the board still answers for a moment, then resets") {
  BoardBench b;
  b.send(proto::Reboot(), 1);
  b.send(proto::Hello(), 2);  // sent at once behind it
  const std::vector<Sent> sent = b.run(1);
  CHECK(BoardBench::reply(sent, 1).id == proto::MSG_ACK);
  CHECK(BoardBench::reply(sent, 2).id == proto::MSG_HELLO_REPLY);  // answered by the old boot
  CHECK(!b.hal.rebooted);
  b.run(10);
  CHECK(b.hal.rebooted);
}

TEST_CASE("GET_STATS tells late ticks, skipped periods and overruns apart") {
  BoardBench b;
  b.run(20);
  proto::Stats r0;
  REQUIRE(b.fw.on(proto::GetStats(), r0) == proto::ERROR_NONE);
  // (run() polls every 100 µs, so the last tick ran on its due time: the next is 1000 µs on.)
  // A pass 1.45 periods late: one period gets no tick of its own, the tick that runs is late.
  b.hal.now += 2450;
  b.fw.poll();
  b.run(5);  // its ticks 50 µs late each: 450 µs past the last one now
  // A pass 0.45 periods late: a late tick, nothing skipped.
  b.hal.now += 1000;
  b.fw.poll();
  b.run(5);
  proto::Stats r;
  REQUIRE(b.fw.on(proto::GetStats(), r) == proto::ERROR_NONE);
  CHECK(r.ticks_skipped - r0.ticks_skipped == 1);
  CHECK(r.ticks_late - r0.ticks_late == 2);
  CHECK(r.tick_max_late_us == 1450);
  // The fake clock stands still inside a tick: no tick ran into the next one.
  CHECK(r.tick_overruns == r0.tick_overruns);
}
