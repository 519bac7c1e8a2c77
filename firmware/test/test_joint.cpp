// test_joint.cpp — the DC joint controller against a small gearmotor model: position and torque
// loops, bumpless switching, soft stops, current caps and telemetry state.
#include "doctest_include.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/control/joint.h"

using namespace synhand;

namespace {

// 6 V 78:1 gearmotor referred to the output shaft: stall 2.8 A, no load 18.85 rad/s at
// 0.12 A; a rigid wall at wall_rad stalls it (a finger on an object).
struct Gearmotor {
  double theta = 0.0, omega = 0.0, current = 0.0;
  double wall_rad = 100.0;
  double cpr = 148.97;
  const double R = 6.0 / 2.8;
  const double Ke = (6.0 - 0.12 * (6.0 / 2.8)) / 18.85;
  const double J = 8.7e-4;
  const double b = Ke * 0.12 / 18.85;  // friction that draws the no-load current

  void step(int16_t pwm, double dt) {
    const double v = 6.0 * pwm / 1000.0;
    current = (v - Ke * omega) / R;
    double acc = (Ke * current - b * omega) / J;
    omega += acc * dt;
    theta += omega * dt;
    if (theta >= wall_rad) {
      theta = wall_rad;
      if (omega > 0) omega = 0;
    }
  }
  int32_t count() const { return static_cast<int32_t>(floor(theta * cpr)); }
  uint16_t adc() const {
    const double c = fabs(current) * 1000.0 / 9.765625;
    return static_cast<uint16_t>(c > 1023 ? 1023 : c + 0.5);
  }
};

JointInput input(const Gearmotor& m, uint16_t cap = kNoCurrentCap) {
  JointInput in;
  in.encoder_count = m.count();
  in.current_adc = m.adc();
  in.dt_us = 1000;
  in.current_cap_ma = cap;
  return in;
}

// Runs n ticks of 1 ms; returns the last PWM.
int16_t run(Joint& j, Gearmotor& m, int n, uint16_t cap = kNoCurrentCap) {
  int16_t pwm = 0;
  for (int i = 0; i < n; ++i) {
    pwm = j.update(input(m, cap));
    // 10 plant steps per tick
    for (int k = 0; k < 10; ++k) m.step(pwm, 1e-4);
  }
  return pwm;
}

}  // namespace

TEST_CASE("joint: encoder counts -> 1e-4 rad, homing with set_position") {
  Joint j;
  JointInput in;
  in.encoder_count = 149;  // 1 rad ≈ 148.97 counts
  in.current_adc = 0;
  in.dt_us = 1000;
  in.current_cap_ma = kNoCurrentCap;
  j.update(in);
  CHECK(j.position() == doctest::Approx(10002).epsilon(0.0005));
  j.set_position(0, 149);
  CHECK(j.position() == 0);
  in.encoder_count = 149 + 1490;
  j.update(in);
  // 10 rad is beyond the int16 position range (±3.27 rad): saturated, never wrapped
  CHECK(j.position() > 32700);
  CHECK(j.position() <= 32767);
  in.encoder_count = 149 - 1490;
  j.update(in);
  CHECK(j.position() < -32700);
  // journal restore: the joint was at -0.5 rad, the encoder restarted at 0
  j.set_position(-5000, 0);
  in.encoder_count = 0;
  j.update(in);
  CHECK(j.position() == doctest::Approx(-5000).epsilon(0.002));
}

TEST_CASE("joint: the position is the encoder's, rounded and saturated, for any count of the 32-bit encoder") {
  // Coarse (the thesis' 148.97/rad), fine (10000/rad: the full int16 range is ±32767 counts)
  // and backwards-counting encoders; counts near every edge of the 16-bit fast path and far
  // beyond it, both signs, checked against the exact quotient and for monotonicity.
  for (float cpr : {148.97f, 10000.0f, 3000.0f, -148.97f}) {
    JointConfig c = joint_config_defaults();
    c.counts_per_rad = cpr;
    Joint j;
    j.configure(c);
    JointInput in;
    in.current_adc = 0;
    in.dt_us = 1000;
    in.current_cap_ma = kNoCurrentCap;
    std::vector<int64_t> counts;
    for (int64_t edge : {0LL, 219LL, 220LL, 32767LL, 32768LL, 65535LL, 65536LL, 1000000LL, 2147483647LL})
      for (int64_t d = -3; d <= 3; ++d)
        for (int64_t sign : {1LL, -1LL}) {
          const int64_t v = sign * edge + d;
          if (v >= INT32_MIN && v <= INT32_MAX) counts.push_back(v);
        }
    for (int64_t v = -40000; v <= 40000; v += 37) counts.push_back(v);
    std::sort(counts.begin(), counts.end());
    int prev = cpr > 0 ? -32768 : 32767;
    long bad = 0;  // counted, one CHECK an encoder: --success prints every assertion
    for (int64_t v : counts) {
      in.encoder_count = static_cast<int32_t>(v);
      j.update(in);
      const double exact = static_cast<double>(v) * 1e4 / cpr;
      // saturated within the last whole count of the range: ±(32767 - 1e4/|cpr|) or beyond
      const double lsb_per_count = 1e4 / std::fabs(cpr);
      bool ok;
      if (std::fabs(exact) <= 32767 - lsb_per_count) {
        ok = std::fabs(j.position() - exact) <= 1.0;
      } else {
        ok = std::fabs(static_cast<double>(j.position())) >= 32767 - lsb_per_count - 1 && (j.position() > 0) == (exact > 0);
      }
      ok = ok && (cpr > 0 ? j.position() >= prev : j.position() <= prev);
      if (!ok && bad++ < 5) MESSAGE("cpr ", cpr, " count ", v, ": ", j.position(), " vs ", exact, ", before ", prev);
      prev = j.position();
    }
    CHECK_MESSAGE(bad == 0, "cpr ", cpr);
  }
}

TEST_CASE("joint: off drives nothing") {
  Joint j;
  Gearmotor m;
  CHECK(run(j, m, 100) == 0);
  CHECK(j.mode() == JOINT_OFF);
  CHECK(j.pwm() == 0);
}

TEST_CASE("joint: position mode reaches a target and holds it") {
  Joint j;
  Gearmotor m;
  run(j, m, 5);
  j.set_mode(JOINT_POSITION);
  // entering position mode holds where the joint is: no motion
  CHECK(run(j, m, 200) == 0);
  CHECK(fabs(m.theta) < 0.01);
  CHECK(j.set_position_target(5000) == 5000);
  run(j, m, 2000);
  CHECK(j.position() == doctest::Approx(5000).epsilon(0.01));
  CHECK(m.theta == doctest::Approx(0.5).epsilon(0.02));
  CHECK(fabs(m.omega) < 0.05);
  // negative target
  j.set_position_target(-3000);
  run(j, m, 2000);
  CHECK(j.position() == doctest::Approx(-3000).epsilon(0.02));
  // moving towards a positive target at a speed the gearmotor can reach (19 rad/s no-load)
  j.set_position_target(10000);
  run(j, m, 100);
  CHECK(m.omega > 1.0);
  CHECK(m.omega < 19.0);
}

TEST_CASE("joint: targets are clamped to the limits; the soft stop pushes back beyond them") {
  JointConfig c = joint_config_defaults();
  c.pos_min_rad = -0.2f;
  c.pos_max_rad = 0.3f;
  Joint j;
  j.configure(c);
  CHECK(j.set_position_target(5000) == 3000);
  CHECK(j.set_position_target(-9000) == -2000);

  // Torque mode drives outwards; past the limit the output turns into a push back.
  Gearmotor m;
  run(j, m, 5);
  j.set_mode(JOINT_TORQUE);
  j.set_torque_target(250);
  bool limited = false;
  for (int i = 0; i < 3000; ++i) {
    const int16_t pwm = run(j, m, 1);
    if (j.position() > 3000) {
      limited = true;
      CHECK((j.flags() & JOINT_FLAG_AT_LIMIT) != 0);
      CHECK(pwm <= 0);
    }
  }
  CHECK(limited);
  // it does not run away: the overshoot stays small
  CHECK(m.theta < 0.36);
  // beyond the limit with the current cap at 0 (a thermal trip): no drive, not even a push back
  m.theta = 0.35;
  m.omega = 0;
  CHECK(run(j, m, 1, 0) == 0);
  CHECK((j.flags() & JOINT_FLAG_AT_LIMIT) != 0);
}

TEST_CASE("joint: torque mode regulates |I| to eq 5.5 against a wall, sign from the target") {
  Joint j;
  Gearmotor m;
  m.wall_rad = 0.2;
  run(j, m, 5);
  j.set_mode(JOINT_TORQUE);
  j.set_torque_target(200);  // 20 mN·m -> 120 + 200·0.622 = 244 mA
  run(j, m, 3000);
  CHECK(j.current_target_ma() == 244);
  CHECK(j.current_abs_ma() == doctest::Approx(244).epsilon(0.05));
  CHECK(m.theta == doctest::Approx(0.2));
  CHECK(j.pwm() > 0);
  CHECK(j.current_ma() > 0);

  // below the deadzone (12.67 mN·m): no drive at all
  j.set_torque_target(100);
  CHECK(run(j, m, 10) == 0);
  CHECK(j.current_target_ma() == 0);
  CHECK((j.flags() & JOINT_FLAG_TORQUE_SHAPED) != 0);

  // above saturation: clipped to 28.52 mN·m -> 297 mA
  j.set_torque_target(2000);
  run(j, m, 3000);
  CHECK(j.current_target_ma() == 297);
  CHECK(j.current_abs_ma() == doctest::Approx(297).epsilon(0.05));

  // a negative torque drives the other way; the current is reported negative
  Gearmotor n;
  n.wall_rad = 100;
  Joint k;
  run(k, n, 5);
  k.set_mode(JOINT_TORQUE);
  k.set_torque_target(-200);
  run(k, n, 50);
  CHECK(k.pwm() < 0);
  CHECK(k.current_ma() <= 0);
  CHECK(k.current_target_ma() == -244);
}

TEST_CASE("joint: mode switches are bumpless") {
  Joint j;
  Gearmotor m;
  m.wall_rad = 0.3;
  run(j, m, 5);
  j.set_mode(JOINT_POSITION);
  j.set_position_target(3500);  // beyond the wall: the loop pushes steadily
  run(j, m, 1500);
  const int16_t before = j.pwm();
  CHECK(before > 0);
  // position -> torque in the same direction: the first torque tick continues from the PWM
  j.set_mode(JOINT_TORQUE);
  j.set_torque_target(250);
  // (The torque target asks for 275 mA where 1.4 A flows: without the transfer the P term
  // alone would drop the PWM by 0.3·1125 = 338 ‰ at once. With it, the output moves only by
  // the integral action, 30 ‰/(mA·s)·1125 mA·1 ms = 34 ‰ per tick.)
  const int16_t first = run(j, m, 1);
  CHECK(abs(first - before) <= 40);
  const int16_t second = run(j, m, 1);
  CHECK(abs(second - first) <= 40);
  run(j, m, 2000);
  const int16_t t_pwm = j.pwm();
  // torque -> position: holds where it is, from the same PWM
  j.set_mode(JOINT_POSITION);
  CHECK(j.position_target() == j.position());
  const int16_t p1 = run(j, m, 1);
  CHECK(abs(p1 - t_pwm) <= 5);
  // torque target reversal: the loop restarts from 0, never slams the old magnitude backwards
  j.set_mode(JOINT_TORQUE);
  j.set_torque_target(250);
  run(j, m, 500);
  CHECK(j.pwm() > 0);
  j.set_torque_target(-250);
  const int16_t r = run(j, m, 1);
  CHECK(r <= 0);
  CHECK(r > -60);
  // -> off: zero at once
  j.set_mode(JOINT_OFF);
  CHECK(run(j, m, 1) == 0);
}

TEST_CASE("joint: the current cap (thermal derate, safe hold) is regulated by the foldback") {
  Joint j;
  Gearmotor m;
  m.wall_rad = 0.1;
  run(j, m, 5);
  j.set_mode(JOINT_POSITION);
  j.set_position_target(5000);  // far past the wall: position loop saturates, stall current
  run(j, m, 1000);
  CHECK(j.current_abs_ma() > 1200);  // regulated at 7/8 of the 1.6 A limit
  CHECK(j.current_abs_ma() < 1500);
  // thermal cap 500 mA
  run(j, m, 2000, 500);
  CHECK(j.current_abs_ma() == doctest::Approx(500).epsilon(0.08));
  CHECK((j.flags() & JOINT_FLAG_CURRENT_LIMITED) != 0);
  // safe-hold cap of 300 mA on top
  j.set_current_cap(300);
  run(j, m, 2000, 500);
  CHECK(j.current_abs_ma() == doctest::Approx(300).epsilon(0.08));
  // cap 0 (tripped): no drive
  CHECK(run(j, m, 2, 0) == 0);
  j.set_current_cap(kNoCurrentCap);
  // no cap: the loop recovers its drive
  run(j, m, 500);
  CHECK(j.current_abs_ma() > 1000);
}

TEST_CASE("joint: a position loop pushing into an object is held below the current limit") {
  // A target a little past a rigid object: the integrator winds the drive up slowly until the
  // current passes the regulated level, with the PWM ceiling still at its maximum. The foldback
  // must take over from the drive applied, not from that maximum: the app latches overcurrent
  // after 100 ms above the limit, and a grasp held in position mode is not a fault.
  const double pasts[] = {0.01, 0.03, 0.1};
  for (double past_rad : pasts) {
    CAPTURE(past_rad);
    Joint j;
    Gearmotor m;
    m.wall_rad = 0.1;
    run(j, m, 5);
    j.set_mode(JOINT_POSITION);
    j.set_position_target(static_cast<int16_t>((m.wall_rad + past_rad) * 1e4));
    int over = 0, longest = 0, peak = 0;
    for (int i = 0; i < 3000; ++i) {
      run(j, m, 1);
      over = (j.flags() & JOINT_FLAG_OVERCURRENT) ? over + 1 : 0;
      if (over > longest) longest = over;
      if (j.current_abs_ma() > peak) peak = j.current_abs_ma();
    }
    CAPTURE(peak);
    CHECK(longest < 50);
    CHECK(j.current_abs_ma() > 1200);  // and it still pushes at the regulated level
    CHECK(j.current_abs_ma() < 1500);
  }
}

TEST_CASE("joint: overcurrent flag above the configured limit") {
  JointConfig c = joint_config_defaults();
  c.current_limit_a = 0.5f;
  c.current_regulate_a = 1.5f;  // larger than the limit: clipped to it
  Joint j;
  j.configure(c);
  JointInput in;
  in.encoder_count = 0;
  in.dt_us = 1000;
  in.current_cap_ma = kNoCurrentCap;
  in.current_adc = 40;  // 390 mA
  for (int i = 0; i < 100; ++i) j.update(in);
  CHECK((j.flags() & JOINT_FLAG_OVERCURRENT) == 0);
  in.current_adc = 60;  // 586 mA
  for (int i = 0; i < 100; ++i) j.update(in);
  CHECK((j.flags() & JOINT_FLAG_OVERCURRENT) != 0);
  // 60 counts are 585.9 mA; the filter, 0.03 counts short after 100 ticks, reads within its
  // settling band of 1/8 count (filter.h) below that
  CHECK(j.current_abs_ma() >= 585);
  CHECK(j.current_abs_ma() <= 586);
}

TEST_CASE("joint: motor polarity and PWM limit") {
  JointConfig c = joint_config_defaults();
  c.motor_reversed = true;
  c.pwm_limit = 600;
  Joint j;
  j.configure(c);
  JointInput in;
  in.encoder_count = 0;
  in.current_adc = 0;
  in.dt_us = 1000;
  in.current_cap_ma = kNoCurrentCap;
  j.update(in);
  j.set_mode(JOINT_POSITION);
  j.set_position_target(10000);
  int16_t out = 0;
  for (int i = 0; i < 50; ++i) out = j.update(in);
  CHECK(out == -600);   // the hardware gets the reversed sign
  CHECK(j.pwm() == 600);  // telemetry in the joint's direction
  CHECK((j.flags() & JOINT_FLAG_PWM_SATURATED) != 0);
}
