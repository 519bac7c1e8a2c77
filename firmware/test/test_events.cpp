// test_events.cpp — each event's arg as docs/protocol.md ("Event arg, per event") says.
#include "doctest_include.h"

#include <algorithm>
#include <cstdlib>

#include "core/storage/config_store.h"
#include "core/storage/eeprom_layout.h"
#include "fw_bench.h"

using namespace synhand;
using test::BoardBench;
using test::Sent;

namespace {

// The args of every event with this code among the frames, in order.
std::vector<uint32_t> args(const std::vector<Sent>& sent, uint8_t code) {
  std::vector<uint32_t> out;
  for (const Sent& s : sent) {
    if (s.id != proto::MSG_EVENT) continue;
    const proto::Event e = s.as<proto::Event>();
    if (e.code == code) out.push_back(e.arg);
  }
  return out;
}

void ok(BoardBench& b, const std::vector<Sent>& sent, uint16_t seq) {
  REQUIRE(BoardBench::reply(sent, seq).id == proto::MSG_ACK);
}

}  // namespace

TEST_CASE("events at boot: the reset cause, why the defaults, no journal") {
  BoardBench b(proto::ROLE_FINGERS, 4, 4, HAL_RESET_EXTERNAL);
  CHECK(args(b.out, proto::EVENTCODE_BOOT) == std::vector<uint32_t>{proto::RESETCAUSE_EXTERNAL});
  CHECK(args(b.out, proto::EVENTCODE_CONFIG_DEFAULTS) == std::vector<uint32_t>{proto::CONFIGDEFAULTSREASON_EMPTY});
  CHECK(args(b.out, proto::EVENTCODE_JOURNAL_EMPTY) == std::vector<uint32_t>{0});

  BoardBench corrupt(proto::ROLE_FINGERS, 4, 4, HAL_RESET_POWER_ON, [](FakeHal& hal) {
    hal.eeprom[0x020] = 0x53;  // a config slot's magic, then garbage
    hal.eeprom[0x021] = 0x48;
  });
  CHECK(args(corrupt.out, proto::EVENTCODE_CONFIG_DEFAULTS) ==
        std::vector<uint32_t>{proto::CONFIGDEFAULTSREASON_CORRUPT});
}

TEST_CASE("the boot event reaches a host whose decoder a reset left inside a frame") {
  // What the host had of a frame the reset cut short: the first half of one, no delimiter.
  uint8_t payload[proto::Telemetry::kLen];
  for (uint8_t i = 0; i < sizeof payload; ++i) payload[i] = static_cast<uint8_t>(0x11 + i);
  uint8_t torn[proto::kMaxWireFrame];
  const uint8_t n = frame_encode(torn, proto::Telemetry::kId, 9, payload, sizeof payload);
  std::vector<uint8_t> wire(torn, torn + n / 2);
  // Then what a board sends from its boot.
  FakeHal hal;
  hal.cause = HAL_RESET_EXTERNAL;
  const BoardInfo info{proto::ROLE_FINGERS, 4, 4, false, 0x1234};
  Firmware fw(hal, info);
  fw.begin();
  wire.insert(wire.end(), hal.tx.begin(), hal.tx.end());
  FrameDecoder host;
  uint32_t boot_cause = 0xFFFFFFFFu;
  for (uint8_t byte : wire) {
    if (host.push(byte) != FrameDecoder::kFrame || host.id() != proto::MSG_EVENT) continue;
    proto::Event e;
    e.unpack(host.payload());
    if (e.code == proto::EVENTCODE_BOOT) boot_cause = e.arg;
  }
  CHECK(boot_cause == proto::RESETCAUSE_EXTERNAL);
}

TEST_CASE("config_saved carries the layout version, journal_restored the record's seq") {
  FakeHal kept;
  {
    BoardBench b;
    b.send(proto::SaveConfig(), 1);
    b.send(proto::SetZero{0x01}, 2);  // a new zero is recorded at once
    const std::vector<Sent> sent = b.run(2000);
    ok(b, sent, 1);
    CHECK(args(sent, proto::EVENTCODE_CONFIG_SAVED) == std::vector<uint32_t>{proto::kConfigLayoutVersion});
    memcpy(kept.eeprom, b.hal.eeprom, sizeof kept.eeprom);
  }
  BoardBench again(proto::ROLE_FINGERS, 4, 4, HAL_RESET_POWER_ON,
                   [&](FakeHal& hal) { memcpy(hal.eeprom, kept.eeprom, sizeof hal.eeprom); });
  CHECK(args(again.out, proto::EVENTCODE_CONFIG_DEFAULTS).empty());
  const std::vector<uint32_t> restored = args(again.out, proto::EVENTCODE_JOURNAL_RESTORED);
  REQUIRE(restored.size() == 1);
  CHECK(restored[0] >= 1);
}

TEST_CASE("safe_state carries the fault word, link_restored the silence, faults_cleared what it cleared") {
  BoardBench b;
  proto::SetMode m;
  m.mask = 1;
  m.mode = proto::MODE_POSITION;
  b.send(m, 1);
  b.run(2);
  const std::vector<Sent> silent = b.run(static_cast<uint32_t>(b.fw.config().link_timeout * 1000.0f) + 250);
  const std::vector<uint32_t> safe = args(silent, proto::EVENTCODE_SAFE_STATE);
  REQUIRE(safe.size() == 1);
  CHECK((safe[0] & proto::FAULT_LINK_TIMEOUT) != 0);
  proto::ClearFaults c;
  c.mask = 0xFFFFFFFFul;  // more than is latched: only what was cleared is reported
  b.send(c, 2);
  const std::vector<Sent> back = b.run(2);
  const std::vector<uint32_t> restored = args(back, proto::EVENTCODE_LINK_RESTORED);
  REQUIRE(restored.size() == 1);
  const uint32_t expect_ms = static_cast<uint32_t>(b.fw.config().link_timeout * 1000.0f) + 250;
  CHECK(restored[0] >= expect_ms - 5);
  CHECK(restored[0] <= expect_ms + 5);
  CHECK(args(back, proto::EVENTCODE_FAULTS_CLEARED) == std::vector<uint32_t>{proto::FAULT_LINK_TIMEOUT});
}

TEST_CASE("fault carries the bits that latched") {
  BoardBench b;
  proto::SetMode m;
  m.mask = 1;
  m.mode = proto::MODE_POSITION;
  b.send(m, 1);
  proto::SetPosition p;
  memset(&p, 0, sizeof p);
  p.mask = 1;
  p.target[0] = 10000;  // 1 rad away; the encoder never moves: drive without counts
  b.send(p, 2);
  proto::Heartbeat hb;
  hb.host_time_us = 0;
  std::vector<Sent> sent;
  for (int i = 0; i < 10; ++i) {
    b.send(hb, 0);
    const std::vector<Sent> s = b.run(100);
    sent.insert(sent.end(), s.begin(), s.end());
  }
  const std::vector<uint32_t> f = args(sent, proto::EVENTCODE_FAULT);
  REQUIRE(f.size() >= 1);
  CHECK(f[0] == proto::fault_encoder(0));
}

TEST_CASE("eeprom_error names the store whose write did not read back") {
  BoardBench b;
  b.hal.eeprom_broken = true;
  b.send(proto::SetZero{0x01}, 1);  // a journal record, written at once
  std::vector<Sent> sent = b.run(200);
  CHECK(args(sent, proto::EVENTCODE_EEPROM_ERROR).at(0) == proto::EEPROMSTORE_JOURNAL);
  CHECK((b.fw.faults_latched() & proto::FAULT_EEPROM_ERROR) != 0);
  b.send(proto::SaveConfig(), 2);
  sent = b.run(2000);
  const std::vector<uint32_t> a = args(sent, proto::EVENTCODE_EEPROM_ERROR);
  CHECK(std::find(a.begin(), a.end(), static_cast<uint32_t>(proto::EEPROMSTORE_CONFIG)) != a.end());
}

TEST_CASE("config_migrated carries the layout version migrated to") {
  proto::Config old;
  proto::config_defaults(old);
  const uint16_t old_len = static_cast<uint16_t>(sizeof old - sizeof old.telemetry_rate);
  BoardBench b(proto::ROLE_FINGERS, 4, 4, HAL_RESET_POWER_ON, [&](FakeHal& hal) {
    HalEeprom e(hal);
    ConfigStore s(e, kEepromConfigSlotA, kEepromConfigSlotB, kEepromConfigSlotSize);
    REQUIRE(s.save(reinterpret_cast<const uint8_t*>(&old), old_len, proto::kConfigLayoutVersion - 1));
    for (int i = 0; i < 200000 && s.busy(); ++i) {
      hal.now += 100;
      s.poll();
    }
    hal.now = 0;
  });
  CHECK(args(b.out, proto::EVENTCODE_CONFIG_MIGRATED) == std::vector<uint32_t>{proto::kConfigLayoutVersion});
}

TEST_CASE("a joint fault cuts every drive in the tick it latches: a faulted board never drives") {
  // Joint 0's driver reports DIAG low while the joints are driven: in the very tick the fault
  // latches (the joints' drives were already written in that tick), every drive is off.
  BoardBench b;
  proto::SetMode m;
  m.mask = 0x0F;
  m.mode = proto::MODE_POSITION;
  b.send(m, 1);
  proto::SetPosition p;
  memset(&p, 0, sizeof p);
  p.mask = 0x0F;
  for (int j = 0; j < 4; ++j) p.target[j] = 5000;  // 0.5 rad away: full drive
  b.send(p, 2);
  b.run(20);
  REQUIRE(b.hal.enabled[0]);
  REQUIRE(b.hal.duty[0] != 0);
  b.hal.diag_ok[0] = false;
  bool latched = false;
  for (int t = 0; t < 50 && !latched; ++t) {
    b.hal.now += 1000;  // one control tick
    b.fw.poll();
    latched = b.fw.state() == proto::BOARDSTATE_FAULTED;
  }
  REQUIRE(latched);
  CHECK((b.fw.faults_latched() & proto::fault_driver(0)) != 0);
  for (int j = 0; j < 4; ++j) {
    CHECK(b.hal.duty[j] == 0);
    CHECK(!b.hal.enabled[j]);
  }
}

TEST_CASE("the slow checks run for every joint: a stuck encoder latches within its fault time plus a round") {
  // Two slots a joint (its I²t model, then its encoder check): each model runs every 2·n_dc ticks
  // with that span, so a joint that is driven but never counts latches encoder_jN after the
  // configured 300 ms, one round (8 ms on a 4-joint board) at most later.
  const uint32_t fault_ms = static_cast<uint32_t>(proto::kDefaultEncoderFaultTime * 1000.0f + 0.5f);
  for (uint8_t j = 0; j < 4; ++j) {
    CAPTURE(j);
    BoardBench b;
    proto::SetMode m;
    m.mask = static_cast<uint8_t>(1u << j);
    m.mode = proto::MODE_POSITION;
    b.send(m, 1);
    proto::SetPosition p;
    memset(&p, 0, sizeof p);
    p.mask = static_cast<uint8_t>(1u << j);
    p.target[j] = 5000;  // 0.5 rad away: full drive, and the encoder never moves
    b.send(p, 2);
    b.hal.cur_adc[j] = 20;  // ~0.2 A: a motor that does not turn draws more, so this one is "free"
    b.run(1);
    uint32_t ms = 0;
    while (ms < 2 * fault_ms && !(b.fw.faults_latched() & proto::fault_encoder(j))) {
      proto::Heartbeat hb;
      hb.host_time_us = 0;
      if (ms % 50 == 0) b.send(hb, 0);
      b.run(1);
      ++ms;
    }
    CHECK(ms >= fault_ms - 10);
    CHECK(ms <= fault_ms + 2 * 4 + 10);
  }
}

TEST_CASE("the I²t model integrates the joint's current at the rate of its slot: 2·n_dc periods a run") {
  // A steady 1.5 A on joint 2 for 3 s, joints off: the board's heat equals a model stepped every
  // millisecond with the same current, to within the rounding of the filtered current.
  BoardBench b;
  b.hal.cur_adc[2] = 154;  // 1504 mA (9.765625 mA a count)
  b.run(3000);
  ThermalModel ref;
  ThermalConfig tc = thermal_config_defaults();
  tc.i_cont_a = b.fw.config().thermal_i_cont[2];
  tc.tau_s = b.fw.config().thermal_tau[2];
  ref.configure(tc);
  for (int t = 0; t < 3000; ++t) ref.update(b.fw.joint(2).current_abs_ma(), 1000);
  // The board's own model, read through telemetry's heat percentage.
  proto::SetTelemetry st;
  st.rate_hz = 100;
  b.send(st, 9);
  const std::vector<Sent> out = b.run(30);
  const std::vector<Sent> tel = BoardBench::only(out, proto::Telemetry::kId);
  REQUIRE(!tel.empty());
  const int pct = tel.back().as<proto::Telemetry>().thermal[2];
  CHECK(pct > 10);  // heated at all
  CHECK(std::abs(pct - static_cast<int>(ref.heat_percent())) <= 2);
}
