// pid_check.cpp — the firmware's PID (core/control/pid.cpp, its tick path in the AVR's inline
// assembly: 16-bit gains, the derivative filter by a product, the overflow-flag branches) run on
// the chip (under simavr) against the reference PID of firmware/test/pid_reference.h in plain C,
// bit for bit: random gains, limits and derivative filters, inputs across the whole int16 range,
// late ticks, races that need the derivative's 17-bit path, and preload/track/reset/restart/
// configure between the updates. test_pid.cpp does the same natively, where none of the
// assembly runs. Prints "PASS <n>" or the first difference on USART0, then sleeps. Built and run
// by tests/avr/test_asm_on_chip_avr.py.
#include <stdint.h>
#include <stdio.h>

#include "chip_check.h"
#include "core/control/pid.h"
#include "test/pid_reference.h"

using synhand::Pid;
using synhand::PidGains;
using synhand::sat16;

namespace {

chip_check::XorShift32 rnd(0x0BADC0DEu);

int32_t next(int32_t lo, int32_t hi) { return lo + static_cast<int32_t>(rnd() % static_cast<uint32_t>(hi - lo + 1)); }

PidGains random_gains(uint16_t k) {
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

uint32_t n = 0;

bool run() {
  for (uint16_t k = 0; k < 60; ++k) {
    Pid a;
    synhand::ref::RefPid b;
    PidGains g = random_gains(k);
    a.configure(g, 1000);
    b.configure(g, 1000);
    int16_t meas = static_cast<int16_t>(next(-3000, 3000));
    for (uint16_t i = 0; i < 400; ++i) {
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
        g = random_gains(static_cast<uint16_t>(next(0, 1000)));
        a.configure(g, 1000);
        b.configure(g, 1000);
        ya = a.output();
        yb = b.output();
      } else {
        // moving, jumping now and then, or racing 2100 LSB a tick one way and then the other
        const uint8_t phase = static_cast<uint8_t>((i / 40) % 4);
        const int32_t race = phase == 1 ? 2100 : (phase == 3 ? -2100 : 0);
        meas = race ? sat16(static_cast<int32_t>(meas) + race)
                    : static_cast<int16_t>(what < 10 ? next(-32768, 32767) : sat16(static_cast<int32_t>(meas) + next(-80, 80)));
        const int16_t sp = static_cast<int16_t>(what < 30 ? next(-32768, 32767) : sat16(static_cast<int32_t>(meas) + next(-2000, 2000)));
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
        fprintf(chip_check::out(), "FAIL case %u step %u: output %d want %d, integrator %ld want %ld\n", k, i, ya, yb,
                static_cast<long>(a.integrator_q16()), static_cast<long>(b.integrator_q16()));
        return false;
      }
    }
  }
  return true;
}

}  // namespace

int main() {
  const bool passed = run();  // before n is read
  chip_check::finish(passed, n);
}
