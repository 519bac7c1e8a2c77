// pid.h — fixed-point PID for the 1 kHz joint loops (position -> PWM, current -> PWM).
//
// Inputs and output are int16 ("LSB" = one unit of them: 1e-4 rad, mA, ‰). Formats:
//   P and D terms  int32, Q16 of the output LSB
//   integrator     int32 Q16 plus an 8-bit fraction: Q24 resolution, so a small Ki still
//                  integrates at 1 kHz, with only byte-aligned shifts on the AVR
//   kp_            output LSB·2^-16 per input LSB              Kp <= 32767
//   ki_            output LSB·2^-24 per input LSB per tick     Ki·dt <= 16
//   kd_            output LSB·2^-12 per input LSB change/tick  Kd/dt <= 131072
// Each gain is a 16-bit mantissa times 1, 2^8 or 2^16 (Gain16): the tick multiplies 16x16 and
// moves bytes. Up to 65535 in its format a gain is exact; above, within 1/512 of its value.
// With dt = 1 ms: Ki resolution 6e-5 output LSB per (input LSB·s), Kd resolution 2.4e-7.
// Output limits lie within ±kOutputLimit.
//
// Anti-windup: dynamic integrator clamping. After every step the integrator is held inside
// [out_min - (P+D), out_max - (P+D)] (widened to include 0) and inside [out_min, out_max],
// so it holds exactly what keeps the output at the limit and never more: when the error
// reverses, the output leaves saturation on the next tick. Limits applied outside the PID
// (current foldback, soft stops) are fed back with track().
//
// Time: update() takes dt in µs. The gains are converted for the nominal period once; a
// tick of another length (the scheduler passes whole multiples of the period after a missed
// tick) scales the integral by the number of periods and the derivative by its inverse,
// rounded to whole periods and capped at kMaxCatchUpTicks.
#pragma once
#include <stdint.h>

#include "core/control/fixed_point.h"

namespace synhand {

// A non-negative gain as m · 256^k: a 16x16 product and a byte move on the AVR, where a 16x32
// product takes seven MULs and twice the registers.
struct Gain16 {
  uint16_t m;
  uint8_t k;  // 0, 1 or 2
  // The nearest such value to v >= 0 (v <= 2^31 - 1), the smallest k that holds it.
  static Gain16 from(int32_t v);
  int32_t value() const { return static_cast<int32_t>(static_cast<uint32_t>(m) << (8 * k)); }
  bool zero() const { return m == 0; }
};

// x · g: |x · g| must stay below 2^31 (the callers clamp x for that).
SYNHAND_ALWAYS_INLINE int32_t mul_gain(int16_t x, Gain16 g) {
  const int32_t p = mul16x16su(x, g.m);
  if (!g.k) return p;
  return g.k == 1 ? p * 256 : p * 65536;  // byte moves; products, as a negative p may not be shifted
}

struct PidGains {
  float kp;          // output LSB per input LSB
  float ki;          // output LSB per (input LSB · s)
  float kd;          // output LSB · s per input LSB, acting on the measurement
  int16_t out_min;   // output LSB, >= -kOutputLimit
  int16_t out_max;   // output LSB, <= kOutputLimit
  uint8_t d_shift;   // derivative low-pass: alpha = 2^-d_shift per tick (0 = unfiltered), 0..8
};

class Pid {
 public:
  static const int16_t kOutputLimit = 4095;
  static const uint8_t kMaxCatchUpTicks = 4;

  Pid();
  // Converts the float gains for ticks of dt_nominal_us. Keeps the integrator (clamped to the
  // new limits) so gains can change while running.
  void configure(const PidGains& g, uint16_t dt_nominal_us);
  // Integrator to 0, derivative history forgotten (the next update has no D kick).
  void reset();
  // Bumpless start: the integrator absorbs the present P term, so the next update() with
  // these inputs returns `output`; the loop then moves on from there by its integral action.
  void preload(int16_t output, int16_t setpoint, int16_t measurement);
  // The output actually applied differed (clamped outside); make the integrator agree.
  void track(int16_t applied);
  int16_t update(int16_t setpoint, int16_t measurement, uint16_t dt_us) {
    return update_periods(setpoint, measurement, periods_in(dt_us, dt_nom_us_, kMaxCatchUpTicks));
  }
  // The same for a tick that covers `periods` whole periods (1 normally; periods_in() of its dt,
  // which a caller with several loops counts once for all).
  int16_t update_periods(int16_t setpoint, int16_t measurement, uint8_t periods);
  // preload(output, setpoint, measurement) and then update_periods(setpoint, measurement,
  // periods), the same state and output, with the error and the P term computed once: a loop
  // that restarts (the torque loop's reversal) does it in one tick.
  int16_t restart_periods(int16_t output, int16_t setpoint, int16_t measurement, uint8_t periods);

  int16_t output() const { return out_; }
  int32_t integrator_q16() const { return integ_q16_; }
  int16_t out_min() const { return out_min_; }
  int16_t out_max() const { return out_max_; }

 private:
  // The integral step of an update and the clamps, with P + D in pd_q16_; e within ±e_lim_i_.
  int16_t integrate(int16_t e, uint8_t ticks);
  // integrate()'s clamps when the integrator or the sum reaches a limit; returns the sum.
  int32_t saturate(int32_t pd);

  friend struct JointLayout;  // firmware/avr/joint_layout.cpp: the fields joint_update.S reads
  Gain16 kp_;
  Gain16 ki_;
  Gain16 kd_;
  int32_t integ_q16_;
  int32_t pd_q16_;      // P + D of the last update, for track()
  int16_t prev_meas_;
  int16_t d_q4_;        // filtered measurement change per tick, input LSB·2^-4 (|.| <= 2047·16)
  int16_t d_lim_q4_;    // |d_q4| bound keeping Kd·d within 2^29
  int16_t e_lim_p_;     // |error| bounds keeping Kp·e within 2^29 and Ki·e within 2^28
  int16_t e_lim_i_;
  int16_t e_lim_pi_;    // the smaller of the two
  int16_t out_min_;
  int16_t out_max_;
  int16_t out_;
  uint16_t dt_nom_us_;
  uint8_t integ_frac_;  // the integrator's bits below Q16
  uint8_t d_shift_;      // for the derivative's rare 32-bit step (its product by d_alpha_q8_ there costs every tick ~55 cycles of registers)
  uint8_t d_alpha_q8_;  // 2^(8 - d_shift): the low-pass step as a product (0: d_shift 0, no filter)
  bool has_d_;          // kd_ != 0, tested in one byte
  bool d_clamp_;        // d_lim_q4_ below what d_q4_ can reach
  bool has_prev_;
};

}  // namespace synhand
