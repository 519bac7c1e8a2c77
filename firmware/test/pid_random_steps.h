// pid_random_steps.h — the random exercise that holds the firmware's PID to its reference
// (pid_reference.h) bit for bit, shared by test_pid.cpp (natively) and avr/pid_check.cpp (on the
// chip, where the PID's inline assembly runs): random gains (with and without D, every
// derivative filter, small to saturating), limits (magnitude loops, asymmetric, degenerate),
// inputs across the whole int16 range and near the limits, late ticks, races that need the
// derivative's 17-bit path, and the calls that change state between updates (preload, track,
// reset, restart, a new configure mid-run); the output and the integrator after every call.
#pragma once
#include <stdint.h>

#include "core/control/fixed_point.h"
#include "core/control/pid.h"
#include "pid_reference.h"

namespace synhand {
namespace test {

struct PidStepMismatch {
  uint16_t case_index;
  uint16_t step;
  int16_t output, want_output;
  int32_t integrator, want_integrator;
};

// A small LCG: the same sequence on the chip and natively.
class PidStepRandom {
 public:
  explicit PidStepRandom(uint32_t seed) : r_(seed) {}
  int32_t operator()(int32_t lo, int32_t hi) {
    r_ = r_ * 1103515245u + 12345u;
    const uint32_t hiword = r_ >> 16;
    r_ = r_ * 1103515245u + 12345u;
    return lo + static_cast<int32_t>(((hiword << 15) ^ (r_ >> 17)) % static_cast<uint32_t>(hi - lo + 1));
  }

 private:
  uint32_t r_;
};

inline PidGains random_pid_gains(PidStepRandom& next, uint16_t k) {
  static const int16_t limits[][2] = {{-1000, 1000}, {0, 1000}, {-300, 700}, {0, 0}, {-4095, 4095}, {5, 5}};
  const int16_t* lim = limits[k % 6];
  PidGains g;
  g.kp = next(0, 1) ? next(0, 4000) * 1e-3f : next(0, 40000) * 1e-3f;
  g.ki = next(0, 3) ? next(0, 20000) * 1.0f : next(0, 2000000) * 1.0f;
  g.kd = (k % 3) ? next(0, 100) * 1e-3f : 0.0f;
  g.out_min = lim[0];
  g.out_max = lim[1];
  g.d_shift = static_cast<uint8_t>(next(0, 8));
  return g;
}

// Runs `cases` random histories of `steps` calls each; returns the number of calls compared and
// calls on_mismatch(const PidStepMismatch&) for each difference (it returns false to stop).
template <class OnMismatch>
uint32_t compare_pid_random_steps(uint32_t seed, uint16_t cases, uint16_t steps, OnMismatch on_mismatch) {
  PidStepRandom next(seed);
  uint32_t n = 0;
  for (uint16_t k = 0; k < cases; ++k) {
    Pid a;
    ref::RefPid b;
    PidGains g = random_pid_gains(next, k);
    a.configure(g, 1000);
    b.configure(g, 1000);
    int16_t meas = static_cast<int16_t>(next(-3000, 3000));
    for (uint16_t i = 0; i < steps; ++i) {
      const int32_t what = next(0, 99);
      int16_t ya, yb;
      if (what < 2) {
        const int16_t out = static_cast<int16_t>(next(-1200, 1200)), sp = static_cast<int16_t>(next(-32768, 32767));
        a.preload(out, sp, meas);
        b.preload(out, sp, meas);
        ya = a.output();
        yb = b.output();
      } else if (what < 4) {
        const int16_t out = static_cast<int16_t>(next(-1200, 1200));
        a.track(out);
        b.track(out);
        ya = a.output();
        yb = b.output();
      } else if (what < 5) {
        a.reset();
        b.reset();
        ya = a.output();
        yb = b.output();
      } else if (what < 6) {
        g = random_pid_gains(next, static_cast<uint16_t>(next(0, 1000)));
        a.configure(g, 1000);
        b.configure(g, 1000);
        ya = a.output();
        yb = b.output();
      } else {
        // a joint that moves (and now and then jumps, or races 2100 LSB a tick one way and then
        // the other: the derivative filter's difference then needs 17 bits), towards a target
        // that now and then steps
        const uint8_t phase = static_cast<uint8_t>((i / 40) % 4);
        const int32_t race = phase == 1 ? 2100 : (phase == 3 ? -2100 : 0);
        meas = race ? sat16(static_cast<int32_t>(meas) + race)
                    : (what < 10 ? static_cast<int16_t>(next(-32768, 32767)) : sat16(static_cast<int32_t>(meas) + next(-80, 80)));
        const int16_t sp = what < 30 ? static_cast<int16_t>(next(-32768, 32767)) : sat16(static_cast<int32_t>(meas) + next(-2000, 2000));
        const uint8_t ticks = static_cast<uint8_t>(what < 90 ? 1 : next(0, 4));
        if (what < 20) {
          const int16_t out = static_cast<int16_t>(next(-1200, 1200));
          ya = a.restart_periods(out, sp, meas, ticks);
          yb = b.restart_periods(out, sp, meas, ticks);
        } else {
          ya = a.update_periods(sp, meas, ticks);
          yb = b.update_periods(sp, meas, ticks);
        }
      }
      ++n;
      if (ya != yb || a.integrator_q16() != b.integrator_q16()) {
        const PidStepMismatch m{k, i, ya, yb, a.integrator_q16(), b.integrator_q16()};
        if (!on_mismatch(m)) return n;
      }
    }
  }
  return n;
}

}  // namespace test
}  // namespace synhand
