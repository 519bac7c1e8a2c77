// test_config_load.cpp — the board distrusts what it loads: a stored config that passes its CRC
// but holds a value outside its range (NaN, a fraction of an enum, a negative gain) runs on that
// value's default, with a fault the host can read; the same holds for a migrated config.
#include "doctest_include.h"

#include <math.h>

#include "core/control/fixed_point.h"
#include "core/storage/config_store.h"
#include "core/storage/eeprom_layout.h"
#include "fw_bench.h"

using namespace synhand;
using test::BoardBench;
using test::Sent;

namespace {

// Stores blob as a valid config of the given layout version, the way a firmware writes it.
void store(FakeHal& hal, const void* blob, uint16_t len, uint16_t version) {
  HalEeprom e(hal);
  ConfigStore s(e, kEepromConfigSlotA, kEepromConfigSlotB, kEepromConfigSlotSize);
  REQUIRE(s.save(static_cast<const uint8_t*>(blob), len, version));
  for (int i = 0; i < 200000 && s.busy(); ++i) {
    hal.now += 100;
    s.poll();
  }
  REQUIRE(!s.busy());
  hal.now = 0;
}

proto::Config poisoned() {
  proto::Config c;
  proto::config_defaults(c);
  c.pos_kp[0] = 1234.0f;        // a good value: kept
  c.pos_kp[2] = -5.0f;          // below its range
  c.torque_k = NAN;             // the divisor of the torque model's current slope
  c.current_filter = 0.5f;      // half an enum
  c.link_timeout = NAN;         // float -> int of a NaN
  c.servo_us_per_rad[1] = INFINITY;
  return c;
}

}  // namespace

TEST_CASE("a stored config with out-of-range values runs on their defaults, with a fault the host reads") {
  const proto::Config bad = poisoned();
  BoardBench b(proto::ROLE_FINGERS, 4, 4, HAL_RESET_POWER_ON,
               [&](FakeHal& hal) { store(hal, &bad, sizeof bad, proto::kConfigLayoutVersion); });
  proto::Config d;
  proto::config_defaults(d);
  const proto::Config& c = b.fw.config();
  CHECK(c.pos_kp[0] == 1234.0f);
  CHECK(c.pos_kp[2] == d.pos_kp[2]);
  CHECK(c.torque_k == d.torque_k);
  CHECK(c.current_filter == d.current_filter);
  CHECK(c.link_timeout == d.link_timeout);
  CHECK(c.servo_us_per_rad[1] == d.servo_us_per_rad[1]);
  CHECK((b.fw.faults_latched() & proto::FAULT_CONFIG_INVALID) != 0);
  CHECK((b.fw.faults_active() & proto::FAULT_CONFIG_INVALID) == 0);  // a record: clearable
  CHECK(b.fw.state() == proto::BOARDSTATE_RUNNING);

  // The boot said which: how many values, and the first of them (parameter, element).
  bool said = false;
  for (const Sent& s : b.out) {
    if (s.id != proto::MSG_EVENT) continue;
    const proto::Event e = s.as<proto::Event>();
    if (e.code != proto::EVENTCODE_CONFIG_VALUES_DEFAULTED) continue;
    said = true;
    CHECK((e.arg & 0xFF) == proto::CFG_POS_KP);
    CHECK(((e.arg >> 8) & 0xFF) == 2);
    CHECK((e.arg >> 16) == 5);
  }
  CHECK(said);

  // And it runs: the torque loop, its slope from the default, drives the joint.
  proto::SetMode m;
  m.mask = 1;
  m.mode = proto::MODE_TORQUE;
  b.send(m, 1);
  proto::SetTorque t;
  memset(&t, 0, sizeof t);
  t.mask = 1;
  t.torque[0] = 200;
  b.send(t, 2);
  const std::vector<Sent> sent = b.run(50);
  CHECK(BoardBench::reply(sent, 1).id == proto::MSG_ACK);
  CHECK(BoardBench::reply(sent, 2).id == proto::MSG_ACK);
  CHECK(b.hal.duty[0] > 0);
}

TEST_CASE("a config migrated from an older layout goes through the same check") {
  // An older layout: the same parameters but the last one, with a NaN gain.
  proto::Config old;
  proto::config_defaults(old);
  old.cur_ki[1] = NAN;
  const uint16_t old_len = static_cast<uint16_t>(sizeof old - sizeof old.telemetry_rate);
  BoardBench b(proto::ROLE_FINGERS, 4, 4, HAL_RESET_POWER_ON,
               [&](FakeHal& hal) { store(hal, &old, old_len, proto::kConfigLayoutVersion - 1); });
  REQUIRE(b.fw.config_status() == CONFIG_MIGRATED);
  proto::Config d;
  proto::config_defaults(d);
  CHECK(b.fw.config().cur_ki[1] == d.cur_ki[1]);
  CHECK((b.fw.faults_latched() & proto::FAULT_CONFIG_INVALID) != 0);
}

TEST_CASE("set_config refuses a fraction of an enum, NaN and infinity; load_defaults is in range") {
  BoardBench b;
  struct Case {
    uint8_t param;
    float value;
  } cases[] = {{proto::CFG_CURRENT_FILTER, 0.5f}, {proto::CFG_SAFE_STATE, 0.25f}, {proto::CFG_TORQUE_K, NAN},
               {proto::CFG_LINK_TIMEOUT, INFINITY}, {proto::CFG_POS_KP, -INFINITY}};
  uint16_t seq = 1;
  for (const Case& k : cases) {
    proto::SetConfig s;
    s.param = k.param;
    s.index = 0;
    s.value = k.value;
    b.send(s, seq);
    const Sent r = BoardBench::reply(b.run(2), seq);
    REQUIRE(r.id == proto::MSG_NACK);
    CHECK(r.as<proto::Nack>().error == proto::ERROR_OUT_OF_RANGE);
    CHECK(r.as<proto::Nack>().detail == k.param);
    ++seq;
  }
  proto::Config d;
  proto::config_defaults(d);
  uint16_t first = 0;
  CHECK(proto::config_sanitize(d, &first) == 0);
}

TEST_CASE("a NaN converted to fixed point stays within the bounds it was given") {
  CHECK(round_sat32(NAN, 1, 1L << 26) == 1);
  CHECK(round_sat32(NAN, -100, 100) == -100);
  CHECK(round_sat32(2.6f, 1, 100) == 3);
}

namespace {
// The thumb board (3 DC joints, a servo, the accelerometers) with config element (param, index)
// at value: set by set_config right after boot (`stored` false), or stored in its EEPROM before
// it booted, so that begin() configured every module from it. Then its joints held in position
// and torque mode, telemetry and the accelerometers streaming, for 80 ms: returns its stream
// frames' payloads and the servo pulses.
std::vector<std::vector<uint8_t>> with_config(uint8_t param, uint8_t index, float value, bool stored) {
  proto::Config c;
  proto::config_defaults(c);
  float* v;
  float lo, hi;
  REQUIRE(proto::config_ref(c, param, index, &v, &lo, &hi));
  *v = value;
  BoardBench b(proto::ROLE_THUMB, 3, 1, HAL_RESET_POWER_ON, [&](FakeHal& hal) {
    if (stored) store(hal, &c, sizeof c, proto::kConfigLayoutVersion);
  });
  uint16_t seq = 1;
  if (!stored) {
    proto::SetConfig sc;
    sc.param = param;
    sc.index = index;
    sc.value = value;
    b.send(sc, seq++);
  }
  b.run(1);
  REQUIRE(*v == value);
  proto::SetTelemetry tel;
  tel.rate_hz = 500;
  b.send(tel, seq++);
  proto::SetAccelStream acc;
  acc.on = 1;
  b.send(acc, seq++);
  proto::SetMode pos;
  pos.mask = 0x3;
  pos.mode = proto::MODE_POSITION;
  b.send(pos, seq++);
  proto::SetMode tq;
  tq.mask = 0x4;
  tq.mode = proto::MODE_TORQUE;
  b.send(tq, seq++);
  proto::SetPosition sp;
  memset(&sp, 0, sizeof sp);
  sp.mask = 0x13;
  sp.target[0] = 3000;
  sp.target[1] = -2000;
  sp.target[4] = 9000;
  b.send(sp, seq++);
  proto::SetTorque st;
  memset(&st, 0, sizeof st);
  st.mask = 0x4;
  st.torque[2] = 200;
  b.send(st, seq++);
  for (uint8_t j = 0; j < 3; ++j) b.hal.cur_adc[j] = static_cast<uint16_t>(60 + 40 * j);
  std::vector<std::vector<uint8_t>> got;
  for (int ms = 0; ms < 80; ++ms) {
    for (uint8_t j = 0; j < 3; ++j) b.hal.enc[j] += 1 + j;  // the joints turn
    for (const Sent& s : b.run(1))
      if (s.id == proto::Telemetry::kId || s.id == proto::AccelBulk::kId) got.push_back(s.payload);
  }
  got.push_back(std::vector<uint8_t>(reinterpret_cast<const uint8_t*>(b.hal.servo_us),
                                     reinterpret_cast<const uint8_t*>(b.hal.servo_us) + sizeof b.hal.servo_us));
  return got;
}
}  // namespace

TEST_CASE("set_config of any parameter does what configuring every module from the config would") {
  // set_config reconfigures only the modules that read what it changed (Firmware::apply_config_of);
  // every parameter and element, at a value off its default, against the same config applied to
  // every module (stored, and loaded at boot).
  int elements = 0, differ = 0;
  proto::Config probe;
  proto::config_defaults(probe);
  float* v;
  float lo, hi;
  for (uint8_t p = 0; proto::config_ref(probe, p, 0, &v, &lo, &hi); ++p) {
    if (p == proto::CFG_TELEMETRY_RATE) continue;  // the rate after boot: set_telemetry sets the present one
    for (uint8_t i = 0; proto::config_ref(probe, p, i, &v, &lo, &hi); ++i) {
      float value;
      if (!proto::config_value_ok(p, lo + 0.5f, lo, hi)) {
        value = *v + 1.0f <= hi ? *v + 1.0f : *v - 1.0f;  // an enum: another whole value
      } else {
        value = *v != 0.0f ? *v * 1.25f : lo + 0.1f * (hi - lo);
        if (value > hi) value = *v * 0.8f;
      }
      INFO("param ", static_cast<int>(p), " default ", *v, " value ", value);
      REQUIRE(proto::config_value_ok(p, value, lo, hi));
      ++elements;
      const std::vector<std::vector<uint8_t>> scoped = with_config(p, i, value, false);
      CHECK(scoped.size() > 40);  // telemetry and accel frames came
      if (scoped != with_config(p, i, value, true)) {
        ++differ;
        MESSAGE("param ", static_cast<int>(p), " index ", static_cast<int>(i));
      }
    }
  }
  CHECK(elements > 60);
  CHECK(differ == 0);
}
