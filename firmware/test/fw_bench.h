// fw_bench.h — a whole board application on a FakeHal, driven frame by frame, for the tests of
// the protocol's corner cases: it sends commands, runs the board for simulated milliseconds and
// decodes what the board answered (replies and stream frames, in the order they were sent).
#pragma once
#include "doctest_include.h"
#include <string.h>

#include <functional>
#include <vector>

#include "core/app/firmware.h"
#include "core/link/frame.h"
#include "fake_hal.h"

namespace synhand {
namespace test {

struct Sent {
  uint8_t id;
  uint16_t seq;
  std::vector<uint8_t> payload;

  template <class M>
  M as() const {
    M m;
    REQUIRE(payload.size() == static_cast<size_t>(M::kLen));
    m.unpack(payload.data());
    return m;
  }
};

struct BoardBench {
  FakeHal hal;
  BoardInfo info;
  Firmware fw;
  std::vector<Sent> out;  // every frame the board sent, since construction

  // before_boot sees the board's hardware (its EEPROM, say) before the firmware starts.
  explicit BoardBench(uint8_t role = proto::ROLE_FINGERS, uint8_t n_dc = 4, uint8_t n_servo = 4,
                      uint8_t reset_cause = HAL_RESET_POWER_ON, std::function<void(FakeHal&)> before_boot = nullptr)
      : info{role, n_dc, n_servo, role == proto::ROLE_THUMB, 0x1234}, fw(hal, info) {
    hal.cause = reset_cause;
    if (before_boot) before_boot(hal);
    boot();
  }

  void boot() {
    fw.begin();
    collect();
  }

  void raw(const uint8_t* p, size_t n) { hal.feed(p, n); }

  void frame(uint8_t id, uint16_t seq, const uint8_t* payload, uint8_t len) {
    uint8_t w[proto::kMaxWireFrame];
    const uint8_t n = frame_encode(w, id, seq, payload, len);
    REQUIRE(n > 0);
    hal.feed(w, n);
  }

  template <class M>
  void send(const M& m, uint16_t seq) {
    uint8_t p[M::kLen + 1];
    m.pack(p);
    frame(M::kId, seq, p, M::kLen);
  }

  // Runs the board for ms milliseconds of simulated time (polled every 100 µs) and returns the
  // frames it sent meanwhile.
  std::vector<Sent> run(uint32_t ms) {
    const size_t first = out.size();
    for (uint32_t i = 0; i < ms * 10; ++i) {
      hal.now += 100;
      fw.poll();
      collect();
    }
    return std::vector<Sent>(out.begin() + static_cast<long>(first), out.end());
  }

  // One pass of the board's loop at hal.now (through hal.clock_script, if set); returns the
  // frames it sent.
  std::vector<Sent> pass() {
    const size_t first = out.size();
    fw.poll();
    collect();
    return std::vector<Sent>(out.begin() + static_cast<long>(first), out.end());
  }

  // Runs until the link watchdog has expired (its configured timeout plus 50 ms).
  void fall_silent() { run(static_cast<uint32_t>(fw.config().link_timeout * 1000.0f) + 50); }

  static std::vector<Sent> only(const std::vector<Sent>& v, uint8_t id) {
    std::vector<Sent> r;
    for (const Sent& s : v)
      if (s.id == id) r.push_back(s);
    return r;
  }
  // The reply (ack, nack or data) to the command with this seq; fails the test if not exactly one.
  static Sent reply(const std::vector<Sent>& v, uint16_t seq) {
    std::vector<Sent> r;
    for (const Sent& s : v)
      if (s.id >= 0x80 && s.id < 0x90 && s.seq == seq) r.push_back(s);
    REQUIRE(r.size() == 1);
    return r[0];
  }
  // The event codes sent, in order.
  static std::vector<uint8_t> events(const std::vector<Sent>& v) {
    std::vector<uint8_t> r;
    for (const Sent& s : v)
      if (s.id == proto::MSG_EVENT) r.push_back(s.as<proto::Event>().code);
    return r;
  }

 private:
  FrameDecoder dec_;
  void collect() {
    for (uint8_t b : hal.tx) {
      if (dec_.push(b) != FrameDecoder::kFrame) continue;
      Sent s;
      s.id = dec_.id();
      s.seq = dec_.seq();
      s.payload.assign(dec_.payload(), dec_.payload() + dec_.payload_len());
      out.push_back(s);
    }
    hal.tx.clear();
  }
};

}  // namespace test
}  // namespace synhand
