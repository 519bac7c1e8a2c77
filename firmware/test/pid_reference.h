// pid_reference.h — the position/current PID as it was before its tick path was rewritten for
// the AVR (16-bit gains and products, the D filter by multiply, fast clamps), with the same
// gain values: the reference test_pid.cpp holds the firmware's Pid to, bit for bit, over random
// gains, histories and late ticks.
#pragma once
#include <stdint.h>

#include "core/control/fixed_point.h"
#include "core/control/pid.h"

namespace synhand {
namespace ref {

class RefPid {
 public:
  static const int16_t kOutputLimit = 4095;
  static const uint8_t kMaxCatchUpTicks = 4;

  RefPid();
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
  // The integral step of an update and the clamps, with P + D in pd_q16_.
  int16_t integrate(int16_t e, uint8_t ticks);

  int32_t kp_q16_;
  int32_t ki_q24_;
  int32_t kd_q12_;
  int32_t integ_q16_;
  int32_t pd_q16_;      // P + D of the last update, for track()
  int16_t prev_meas_;
  int16_t d_q4_;        // filtered measurement change per tick, input LSB·2^-4 (|.| <= 2047·16)
  int16_t d_lim_q4_;    // |d_q4| bound keeping Kd·d within 2^29
  int16_t e_lim_p_;     // |error| bounds keeping Kp·e within 2^29 and Ki·e within 2^28
  int16_t e_lim_i_;
  int16_t out_min_;
  int16_t out_max_;
  int16_t out_;
  uint16_t dt_nom_us_;
  uint8_t integ_frac_;  // the integrator's bits below Q16
  uint8_t d_shift_;
  bool has_prev_;
};


namespace {
const int32_t kTermLimitQ16 = 1L << 29;  // 8192 output LSB: far past any limit, room for P+I+D
const int32_t kIncLimitQ24 = 1L << 28;   // 16 output LSB per tick into the integrator

int16_t bound_for(int32_t gain, int32_t limit, int16_t cap) {
  if (gain <= 0) return cap;
  const int32_t b = limit / gain;
  return b > cap ? cap : static_cast<int16_t>(b < 1 ? 1 : b);
}

inline int16_t clamp16(int16_t v, int16_t lim) { return v > lim ? lim : (v < -lim ? static_cast<int16_t>(-lim) : v); }

// setpoint - measurement in 16 bits, saturated.
inline int16_t error16(int16_t sp, int16_t meas) { return sat16(static_cast<int32_t>(sp) - meas); }
}  // namespace

inline RefPid::RefPid()
    : kp_q16_(0), ki_q24_(0), kd_q12_(0), integ_q16_(0), pd_q16_(0), prev_meas_(0), d_q4_(0), d_lim_q4_(1),
      e_lim_p_(32767), e_lim_i_(32767), out_min_(0), out_max_(0), out_(0), dt_nom_us_(1000), integ_frac_(0),
      d_shift_(0), has_prev_(false) {}

inline void RefPid::configure(const PidGains& g, uint16_t dt_nominal_us) {
  dt_nom_us_ = dt_nominal_us ? dt_nominal_us : 1000;
  const float dt_s = static_cast<float>(dt_nom_us_) * 1e-6f;
  // the firmware's 16-bit gains (Gain16): the reference multiplies their values 16x32
  kp_q16_ = Gain16::from(round_sat32(g.kp * 65536.0f, 0, 32767L * 65536L)).value();
  ki_q24_ = Gain16::from(round_sat32(g.ki * dt_s * 16777216.0f, 0, kIncLimitQ24)).value();
  kd_q12_ = Gain16::from(round_sat32(g.kd / dt_s * 4096.0f, 0, kTermLimitQ16)).value();
  e_lim_p_ = bound_for(kp_q16_, kTermLimitQ16, 32767);
  e_lim_i_ = bound_for(ki_q24_, kIncLimitQ24, 32767);
  d_lim_q4_ = bound_for(kd_q12_, kTermLimitQ16, 2047 * 16);
  int16_t lo = g.out_min < -kOutputLimit ? static_cast<int16_t>(-kOutputLimit) : g.out_min;
  int16_t hi = g.out_max > kOutputLimit ? kOutputLimit : g.out_max;
  if (hi < lo) hi = lo;
  out_min_ = lo;
  out_max_ = hi;
  d_shift_ = g.d_shift > 11 ? 11 : g.d_shift;
  integ_q16_ = clamp32(integ_q16_, static_cast<int32_t>(out_min_ < 0 ? out_min_ : 0) * 65536L,
                       static_cast<int32_t>(out_max_ > 0 ? out_max_ : 0) * 65536L);
}

inline void RefPid::reset() {
  integ_q16_ = 0;
  integ_frac_ = 0;
  d_q4_ = 0;
  pd_q16_ = 0;
  has_prev_ = false;
  out_ = 0;
}

inline void RefPid::preload(int16_t output, int16_t setpoint, int16_t measurement) {
  prev_meas_ = measurement;
  has_prev_ = true;
  d_q4_ = 0;
  pd_q16_ = mul16x32(clamp16(error16(setpoint, measurement), e_lim_p_), kp_q16_);
  track(output);
}

inline void RefPid::track(int16_t applied) {
  const int32_t a = clamp32(applied, out_min_, out_max_);
  integ_q16_ = clamp32(a * 65536L - pd_q16_, static_cast<int32_t>(out_min_ < 0 ? out_min_ : 0) * 65536L,
                       static_cast<int32_t>(out_max_ > 0 ? out_max_ : 0) * 65536L);
  integ_frac_ = 0;
  out_ = static_cast<int16_t>(a);
}

inline int16_t RefPid::integrate(int16_t e, uint8_t ticks) {
  const int32_t pd = pd_q16_;
  // I: Q24 increment split into whole Q16 steps and a carried 8-bit fraction. The low byte of
  // a two's complement value is the non-negative remainder of the floor, so nothing is lost.
  int32_t inc = mul16x32(clamp16(e, e_lim_i_), ki_q24_);
  if (ticks != 1) inc = mul_small(inc, ticks);  // ticks <= 4 keeps |inc| <= 2^30
  const uint16_t frac = static_cast<uint16_t>(integ_frac_ + static_cast<uint8_t>(inc));
  integ_frac_ = static_cast<uint8_t>(frac);
  integ_q16_ += (inc >> 8) + (frac >> 8);  // |integ| <= 2^28, |inc >> 8| <= 2^22

  // Dynamic clamp: the integrator stays within [out_min, out_max] (widened to 0), and when
  // the sum saturates it keeps exactly what brings the output to the limit (never less than
  // 0 on that side), the same bound as [out_min - (P+D), out_max - (P+D)] but compared only
  // on the saturated path.
  // Q16 by multiplying: a left shift of a negative value is undefined in C++14 (the same code).
  const int32_t max_q16 = static_cast<int32_t>(out_max_) * 65536L;
  const int32_t min_q16 = static_cast<int32_t>(out_min_) * 65536L;
  if (integ_q16_ > max_q16 && integ_q16_ > 0) {
    integ_q16_ = max_q16 > 0 ? max_q16 : 0;
    integ_frac_ = 0;
  } else if (integ_q16_ < min_q16 && integ_q16_ < 0) {
    integ_q16_ = min_q16 < 0 ? min_q16 : 0;
    integ_frac_ = 0;
  }
  int32_t sum = pd + integ_q16_;
  if (sum > max_q16) {
    if (integ_q16_ > 0) {
      integ_q16_ = max_q16 - pd;
      if (integ_q16_ < 0) integ_q16_ = 0;
      integ_frac_ = 0;
    }
    sum = max_q16;
  } else if (sum < min_q16) {
    if (integ_q16_ < 0) {
      integ_q16_ = min_q16 - pd;
      if (integ_q16_ > 0) integ_q16_ = 0;
      integ_frac_ = 0;
    }
    sum = min_q16;
  }
  out_ = static_cast<int16_t>(round_q16(sum));
  return out_;
}

inline int16_t RefPid::update_periods(int16_t setpoint, int16_t measurement, uint8_t ticks) {
  // ticks: whole periods since the last update, 1 on every normal tick (the fast path).

  const int16_t e = error16(setpoint, measurement);

  // P
  int32_t pd = mul16x32(clamp16(e, e_lim_p_), kp_q16_);

  // D on the measurement, so a setpoint step gives no kick. Skipped when Kd = 0 (current loop).
  if (kd_q12_) {
    const int32_t dm32 = has_prev_ ? static_cast<int32_t>(measurement) - prev_meas_ : 0;
    // 2047 LSB per tick is beyond any joint speed (204 rad/s) and keeps dm·16 in 16 bits.
    int16_t dm = static_cast<int16_t>(dm32 > 2047 ? 2047 : (dm32 < -2047 ? -2047 : dm32));
    if (ticks > 1) dm = div_small(dm, ticks);
    // (in 32 bits: with the AVR's 16-bit int the original wrapped here when the difference
    // needed 17 bits; natively it was this)
    d_q4_ = static_cast<int16_t>(d_q4_ + ((static_cast<int32_t>(static_cast<int16_t>(dm * 16)) - d_q4_) >> d_shift_));
    pd -= mul16x32(clamp16(d_q4_, d_lim_q4_), kd_q12_);
  }
  prev_meas_ = measurement;
  has_prev_ = true;
  pd_q16_ = pd;  // P and D each within ±2^29
  return integrate(e, ticks);
}

inline int16_t RefPid::restart_periods(int16_t output, int16_t setpoint, int16_t measurement, uint8_t ticks) {
  // preload(output, setpoint, measurement), then update_periods(setpoint, measurement, ticks):
  // the update would find the P term preload just computed and no change of the measurement (no
  // D), so only its integral step and its clamps are left to do. preload's lines written out
  // here: calling it from the joint's flattened update cost every tick ~120 cycles of registers.
  const int16_t e = error16(setpoint, measurement);
  prev_meas_ = measurement;
  has_prev_ = true;
  d_q4_ = 0;
  pd_q16_ = mul16x32(clamp16(e, e_lim_p_), kp_q16_);
  track(output);
  return integrate(e, ticks);
}


}  // namespace ref
}  // namespace synhand
