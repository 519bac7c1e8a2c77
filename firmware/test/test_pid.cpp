// test_pid.cpp — the fixed-point PID: gains, windup and recovery, bumpless transfer, limits, and
// the same numbers as its reference (pid_reference.h) bit for bit.
#include "doctest_include.h"

#include <cmath>
#include <initializer_list>

#include "core/control/pid.h"
#include "pid_random_steps.h"

using namespace synhand;

namespace {
PidGains gains(float kp, float ki, float kd, int16_t lo = -1000, int16_t hi = 1000) {
  PidGains g;
  g.kp = kp;
  g.ki = ki;
  g.kd = kd;
  g.out_min = lo;
  g.out_max = hi;
  g.d_shift = 0;
  return g;
}
}  // namespace

TEST_CASE("pid: proportional output matches the float gain") {
  Pid p;
  p.configure(gains(0.4f, 0.0f, 0.0f), 1000);
  CHECK(p.update(1000, 0, 1000) == 400);
  CHECK(p.update(0, 1000, 1000) == -400);
  CHECK(p.update(5, 0, 1000) == 2);  // 2.0
  p.configure(gains(0.0123f, 0.0f, 0.0f), 1000);
  CHECK(p.update(10000, 0, 1000) == 123);
}

TEST_CASE("pid: integral accumulates Ki·e·dt exactly in fixed point") {
  Pid p;
  p.configure(gains(0.0f, 30.0f, 0.0f), 1000);  // 30 per (LSB·s)
  // e = 10 for 1 s -> I = 30·10·1 = 300
  int16_t out = 0;
  for (int i = 0; i < 1000; ++i) out = p.update(10, 0, 1000);
  CHECK(out == doctest::Approx(300).epsilon(0.002));
  // small Ki still integrates (Q24 resolution per tick)
  Pid q;
  q.configure(gains(0.0f, 0.1f, 0.0f), 1000);
  for (int i = 0; i < 10000; ++i) out = q.update(100, 0, 1000);  // 0.1·100·10 s = 100
  CHECK(out == doctest::Approx(100).epsilon(0.01));
  // 0.001 per (LSB·s) is 1e-6 per tick: still integrates, to within 1 %
  Pid r;
  r.configure(gains(0.0f, 0.001f, 0.0f), 1000);
  for (int i = 0; i < 100000; ++i) out = r.update(1000, 0, 1000);  // 0.001·1000·100 s = 100
  CHECK(out == doctest::Approx(100).epsilon(0.01));
  // negative errors carry the fraction the same way (no drift from the floor)
  Pid n;
  n.configure(gains(0.0f, 0.001f, 0.0f), 1000);
  for (int i = 0; i < 100000; ++i) out = n.update(0, 1000, 1000);
  CHECK(out == doctest::Approx(-100).epsilon(0.01));
}

TEST_CASE("pid: derivative acts on the measurement, not the setpoint") {
  Pid p;
  p.configure(gains(0.0f, 0.0f, 0.01f), 1000);  // 0.01 ·s/LSB = 10 per LSB/tick
  p.update(0, 0, 1000);
  CHECK(p.update(5000, 0, 1000) == 0);        // setpoint step: no kick
  CHECK(p.update(5000, 10, 1000) == -100);    // measurement rises 10/tick -> -10·10
  CHECK(p.update(5000, 10, 1000) == 0);
}

TEST_CASE("pid: output limits hold for any error") {
  Pid p;
  p.configure(gains(5.0f, 100.0f, 0.0f, -300, 700), 1000);
  for (int i = 0; i < 100; ++i) {
    CHECK(p.update(30000, -30000, 1000) == 700);
  }
  for (int i = 0; i < 100; ++i) {
    CHECK(p.update(-30000, 30000, 1000) == -300);
  }
  // extreme inputs do not overflow the int32 terms
  CHECK(p.update(32767, -32768, 1000) == 700);
  CHECK(p.update(-32768, 32767, 1000) == -300);
}

TEST_CASE("pid: anti-windup bounds the integrator while saturated and recovers at once") {
  Pid p;
  p.configure(gains(1.0f, 50.0f, 0.0f), 1000);
  // Saturated for 10 s by a large error (P alone = 2000 > 1000).
  for (int i = 0; i < 10000; ++i) CHECK(p.update(2000, 0, 1000) == 1000);
  // Dynamic clamping: P already saturates, so the integrator holds nothing.
  CHECK(p.integrator_q16() == 0);
  // Error reverses: the output leaves saturation on the first tick and follows P.
  CHECK(p.update(-100, 0, 1000) == -105);  // P = -100, I = 50·(-100)·1 ms = -5

  // A milder error (P = 400 < limit): I fills only up to what the limit needs.
  Pid q;
  q.configure(gains(1.0f, 50.0f, 0.0f), 1000);
  for (int i = 0; i < 10000; ++i) q.update(400, 0, 1000);
  CHECK(q.output() == 1000);
  CHECK((q.integrator_q16() >> 16) <= 600);
  CHECK((q.integrator_q16() >> 16) >= 599);
  // Target reached (e = 0): the output drops to I = 600 at once, not stuck at 1000.
  int16_t o = q.update(0, 0, 1000);
  CHECK(o <= 600);
  // Reversed error: leaves saturation and crosses zero within 600/(50·100) s = 120 ms.
  int ticks = 0;
  while (q.update(-100, 0, 1000) > 0 && ticks < 1000) ++ticks;
  CHECK(ticks <= 120);

  // A naive clamp to [min, max] only would hold I = 1000 and take longer: the dynamic bound
  // is what gives the short recovery above.
}

TEST_CASE("pid: bumpless preload and tracking") {
  Pid p;
  p.configure(gains(0.4f, 0.8f, 0.004f), 1000);
  p.preload(321, 5000, 5000);
  // Holding (setpoint == measurement): exactly the preloaded output, no jump.
  CHECK(p.update(5000, 5000, 1000) == 321);
  CHECK(p.update(5000, 5000, 1000) == 321);
  // Negative preload too.
  p.preload(-650, -40, -40);
  CHECK(p.update(-40, -40, 1000) == -650);
  // With an error present the integrator absorbs the P step: still no jump, then the
  // integral action moves the output on (P = 0.4·500 = 200 is not applied at once).
  p.preload(100, 500, 0);
  CHECK(p.update(500, 0, 1000) == 100);
  int16_t o = 100;
  for (int i = 0; i < 100; ++i) o = p.update(500, 0, 1000);
  CHECK(o == 140);  // + 0.8·500·0.1 s
  // An external limit fed back: the next output continues from the applied value.
  p.preload(0, 0, 0);
  p.update(1000, 0, 1000);  // P = 400
  p.track(250);
  CHECK(p.update(1000, 0, 1000) == doctest::Approx(250).epsilon(0.01));
  // reset: nothing left
  p.reset();
  CHECK(p.update(0, 0, 1000) == 0);
}

TEST_CASE("pid: a tick of two periods integrates twice and differentiates per period") {
  Pid a, b;
  a.configure(gains(0.0f, 20.0f, 0.0f), 1000);
  b.configure(gains(0.0f, 20.0f, 0.0f), 1000);
  for (int i = 0; i < 100; ++i) a.update(50, 0, 1000);
  for (int i = 0; i < 50; ++i) b.update(50, 0, 2000);
  CHECK(a.output() == b.output());

  Pid d;
  d.configure(gains(0.0f, 0.0f, 0.01f), 1000);
  d.update(0, 0, 1000);
  CHECK(d.update(0, 20, 2000) == -100);  // 20 LSB over 2 periods = 10/period
  // dt = 0 does not integrate
  Pid z;
  z.configure(gains(0.0f, 1000.0f, 0.0f), 1000);
  CHECK(z.update(100, 0, 0) == 0);
}

TEST_CASE("pid: magnitude loop with out_min = 0 never goes negative") {
  Pid p;
  p.configure(gains(0.3f, 30.0f, 0.0f, 0, 1000), 1000);
  for (int i = 0; i < 200; ++i) CHECK(p.update(0, 500, 1000) == 0);
  CHECK(p.integrator_q16() == 0);
}

TEST_CASE("pid: the periods of a tick are its dt rounded to whole periods, capped; catch-up by additions") {
  // periods_in against the division it replaces: round(dt / nom), at most the cap.
  // (One assertion for the whole sweep: a passing run with --success prints every assertion.)
  uint32_t wrong = 0, first_wrong_dt = 0;
  for (uint16_t nom : {1000u, 500u, 14000u, 20000u}) {
    for (uint32_t dt = 0; dt <= 65535u; dt += (dt < 10u * nom ? 1u : 97u)) {
      const uint32_t want = (dt + nom / 2) / nom;
      const uint8_t got = periods_in(static_cast<uint16_t>(dt), nom, Pid::kMaxCatchUpTicks);
      if (got != (want > Pid::kMaxCatchUpTicks ? Pid::kMaxCatchUpTicks : want) && !wrong++) first_wrong_dt = dt;
    }
  }
  CAPTURE(first_wrong_dt);
  CHECK(wrong == 0);
  for (int32_t v : {0L, 1L, -1L, 123456789L, -268435456L, 268435455L}) {
    for (uint8_t n = 0; n <= 4; ++n) CHECK(mul_small(v, n) == v * n);
  }
  // Update by dt and by its periods: the same step.
  Pid a, b;
  a.configure(gains(2.0f, 50.0f, 0.01f), 1000);
  b.configure(gains(2.0f, 50.0f, 0.01f), 1000);
  for (uint16_t dt : {1000u, 3000u, 1000u, 1600u, 0u, 5000u}) {
    CHECK(a.update(200, 0, dt) == b.update_periods(200, 0, periods_in(dt, 1000, Pid::kMaxCatchUpTicks)));
    CHECK(a.integrator_q16() == b.integrator_q16());
  }
}

TEST_CASE("pid: restart_periods is preload then update_periods, state and output, for any history") {
  // Random gains (with and without D), histories, outputs, targets and catch-up counts: both
  // ways from the same state, compared after the restart and after the next update.
  uint32_t r = 12345u;
  auto next = [&r](int32_t lo, int32_t hi) {
    r = r * 1103515245u + 12345u;
    return lo + static_cast<int32_t>((r >> 8) % static_cast<uint32_t>(hi - lo + 1));
  };
  int mismatches = 0;
  for (int k = 0; k < 3000; ++k) {
    PidGains g = gains(next(0, 4000) * 1e-3f, next(0, 20000) * 1.0f, (k % 2) ? next(0, 50) * 1e-3f : 0.0f,
                       static_cast<int16_t>(k % 3 ? -1000 : 0), 1000);
    g.d_shift = static_cast<uint8_t>(k % 4);
    Pid a, b;
    a.configure(g, 1000);
    for (int h = next(0, 5); h > 0; --h) a.update_periods(static_cast<int16_t>(next(-3000, 3000)), static_cast<int16_t>(next(-3000, 3000)), 1);
    b = a;
    const int16_t out = static_cast<int16_t>(next(-1200, 1200));
    const int16_t sp = static_cast<int16_t>(next(-32768, 32767)), meas = static_cast<int16_t>(next(-32768, 32767));
    const uint8_t periods = static_cast<uint8_t>(next(1, 4));
    a.preload(out, sp, meas);
    const int16_t ya = a.update_periods(sp, meas, periods);
    const int16_t yb = b.restart_periods(out, sp, meas, periods);
    const int16_t sp2 = static_cast<int16_t>(next(-3000, 3000)), m2 = static_cast<int16_t>(next(-3000, 3000));
    const bool same = ya == yb && a.integrator_q16() == b.integrator_q16() && a.update_periods(sp2, m2, 1) == b.update_periods(sp2, m2, 1) &&
                      a.integrator_q16() == b.integrator_q16();
    if (!same) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("pid: the tick path computes what the reference PID does, bit for bit, for any gains, history and tick") {
  // pid_random_steps.h: 600 random histories of 400 calls (avr/pid_check.cpp runs them on the chip)
  long mismatches = 0;
  const uint32_t steps = test::compare_pid_random_steps(0xC0FFEEu, 600, 400, [&mismatches](const test::PidStepMismatch& m) {
    if (mismatches++ < 5)
      MESSAGE("case ", m.case_index, " step ", m.step, ": ", m.output, " vs ", m.want_output, ", integrator ", m.integrator, " vs ",
              m.want_integrator);
    return true;
  });
  MESSAGE(steps, " steps compared");
  CHECK(steps == 600u * 400u);
  CHECK(mismatches == 0);
}

TEST_CASE("pid: a gain is a 16-bit mantissa and a byte exponent, within 1/512 of its value") {
  // Counted, one CHECK at the end: 200 000 cases (--success, as PlatformIO runs the tests,
  // prints every assertion).
  uint32_t r = 99u;
  long bad = 0;
  for (int i = 0; i < 200000; ++i) {
    r = r * 1103515245u + 12345u;
    // every magnitude from 1 to 2^31 - 1, and the edges of each format
    const int shift = static_cast<int>(r % 31u);
    r = r * 1103515245u + 12345u;
    int32_t v = static_cast<int32_t>(((r >> 1) >> (30 - shift)) | (1u << shift)) & 0x7FFFFFFF;
    const int32_t edges[] = {0, 1, 65535, 65536, 0xFFFF7F, 0xFFFF80, 0x7FFFFFFF};
    if (i < 7) v = edges[i];
    const Gain16 g = Gain16::from(v);
    bool ok = g.k <= 2;
    if (v <= 65535) {
      ok = ok && g.value() == v && g.k == 0;
    } else {
      ok = ok && g.m >= 256;  // the smallest exponent that holds it
      ok = ok && std::fabs(static_cast<double>(g.value()) - v) <= v / 512.0;
    }
    // the tick's product equals the plain one for inputs the callers allow (|x·g| < 2^31)
    const int16_t x = static_cast<int16_t>(r >> 16);
    const int64_t want = static_cast<int64_t>(x) * g.value();
    if (want > -2147483647LL && want < 2147483647LL) ok = ok && mul_gain(x, g) == want;
    if (!ok && bad++ < 5) MESSAGE("v ", v, ": m ", g.m, " k ", int(g.k), " value ", g.value(), ", x ", x);
  }
  CHECK(bad == 0);
}
