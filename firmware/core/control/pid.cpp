// pid.cpp — fixed-point PID; the formats and the anti-windup rule are described in pid.h.
// The tick path is written for the AVR: 16-bit operands wherever the range allows (a 16x32
// multiply costs less than a 32x32 one), and only shifts by whole bytes (a 32-bit shift by n
// bits is an n-pass loop there).
#include "core/control/pid.h"

#include "core/control/fixed_point.h"

namespace synhand {

const int16_t Pid::kOutputLimit;
const uint8_t Pid::kMaxCatchUpTicks;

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
inline int16_t error16(int16_t sp, int16_t meas) { return sub_sat16(sp, meas); }
}  // namespace

Pid::Pid()
    : kp_(Gain16{0, 0}), ki_(Gain16{0, 0}), kd_(Gain16{0, 0}), integ_q16_(0), pd_q16_(0), prev_meas_(0), d_q4_(0), d_lim_q4_(1),
      e_lim_p_(32767), e_lim_i_(32767), e_lim_pi_(32767), out_min_(0), out_max_(0), out_(0), dt_nom_us_(1000), integ_frac_(0),
      d_shift_(0), d_alpha_q8_(0), has_d_(false), d_clamp_(false), has_prev_(false) {}

Gain16 Gain16::from(int32_t v) {
  Gain16 g;
  if (v <= 0) {
    g.m = 0;
    g.k = 0;
  } else if (v <= 0xFFFFL) {
    g.m = static_cast<uint16_t>(v);
    g.k = 0;
  } else if (v <= 0xFFFF7FL) {  // (v + 128) >> 8 still fits 16 bits
    g.m = static_cast<uint16_t>((v + 128) >> 8);
    g.k = 1;
  } else {
    const int32_t m = (v >> 16) + ((v >> 15) & 1);  // rounded, without v + 2^15 overflowing
    g.m = static_cast<uint16_t>(m > 32767 ? 32767 : m);  // value() < 2^31
    g.k = 2;
  }
  return g;
}

void Pid::configure(const PidGains& g, uint16_t dt_nominal_us) {
  dt_nom_us_ = dt_nominal_us ? dt_nominal_us : 1000;
  const float dt_s = static_cast<float>(dt_nom_us_) * 1e-6f;
  kp_ = Gain16::from(round_sat32(g.kp * 65536.0f, 0, 32767L * 65536L));
  ki_ = Gain16::from(round_sat32(g.ki * dt_s * 16777216.0f, 0, kIncLimitQ24));
  kd_ = Gain16::from(round_sat32(g.kd / dt_s * 4096.0f, 0, kTermLimitQ16));
  e_lim_p_ = bound_for(kp_.value(), kTermLimitQ16, 32767);
  e_lim_i_ = bound_for(ki_.value(), kIncLimitQ24, 32767);
  d_lim_q4_ = bound_for(kd_.value(), kTermLimitQ16, 2047 * 16);
  e_lim_pi_ = e_lim_p_ < e_lim_i_ ? e_lim_p_ : e_lim_i_;
  d_clamp_ = d_lim_q4_ < 2047 * 16;  // |d_q4_| <= 2047·16 always
  int16_t lo = g.out_min < -kOutputLimit ? static_cast<int16_t>(-kOutputLimit) : g.out_min;
  int16_t hi = g.out_max > kOutputLimit ? kOutputLimit : g.out_max;
  if (hi < lo) hi = lo;
  out_min_ = lo;
  out_max_ = hi;
  d_shift_ = g.d_shift > 8 ? 8 : g.d_shift;
  d_alpha_q8_ = d_shift_ ? static_cast<uint8_t>(256u >> d_shift_) : 0;
  has_d_ = !kd_.zero();
  integ_q16_ = clamp32(integ_q16_, static_cast<int32_t>(out_min_ < 0 ? out_min_ : 0) * 65536L,
                       static_cast<int32_t>(out_max_ > 0 ? out_max_ : 0) * 65536L);
}

void Pid::reset() {
  integ_q16_ = 0;
  integ_frac_ = 0;
  d_q4_ = 0;
  pd_q16_ = 0;
  has_prev_ = false;
  out_ = 0;
}

void Pid::preload(int16_t output, int16_t setpoint, int16_t measurement) {
  prev_meas_ = measurement;
  has_prev_ = true;
  d_q4_ = 0;
  pd_q16_ = mul_gain(clamp16(error16(setpoint, measurement), e_lim_p_), kp_);
  track(output);
}

void Pid::track(int16_t applied) {
  const int32_t a = clamp32(applied, out_min_, out_max_);
  integ_q16_ = clamp32(a * 65536L - pd_q16_, static_cast<int32_t>(out_min_ < 0 ? out_min_ : 0) * 65536L,
                       static_cast<int32_t>(out_max_ > 0 ? out_max_ : 0) * 65536L);
  integ_frac_ = 0;
  out_ = static_cast<int16_t>(a);
}

int32_t Pid::saturate(int32_t pd) {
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
  return sum;
}

SYNHAND_ALWAYS_INLINE int16_t Pid::integrate(int16_t e, uint8_t ticks) {
  const int32_t pd = pd_q16_;
  // I: Q24 increment split into whole Q16 steps and a carried 8-bit fraction. The low byte of
  // a two's complement value is the non-negative remainder of the floor, so nothing is lost.
  int32_t inc = mul_gain(e, ki_);  // e within ±e_lim_i_: the caller's clamp
  if (ticks != 1) inc = mul_small(inc, ticks);  // ticks <= 4 keeps |inc| <= 2^30
  const uint16_t frac = static_cast<uint16_t>(integ_frac_ + static_cast<uint8_t>(inc));
  integ_frac_ = static_cast<uint8_t>(frac);
  const int32_t integ = integ_q16_ + (inc >> 8) + (frac >> 8);  // |integ| <= 2^28, |inc >> 8| <= 2^22
  integ_q16_ = integ;

  // The clamps of saturate() act only at a limit. Compared by the integer parts in 16 bits
  // (x < n·2^16 exactly when its upper half is below n): inside [out_min, out_max) neither the
  // integrator nor the sum needs them, and the sum's upper half, rounded, is the output.
  const int16_t ih = static_cast<int16_t>(integ >> 16);
  if (ih >= out_min_ && ih < out_max_) {
    const int32_t sum = pd + integ;
    const int16_t sh = static_cast<int16_t>(sum >> 16);
    if (sh >= out_min_ && sh < out_max_) {
      out_ = static_cast<int16_t>(sh + ((static_cast<uint16_t>(sum) & 0x8000u) ? 1 : 0));  // round_q16(sum)
      return out_;
    }
  }
  out_ = static_cast<int16_t>(round_q16(saturate(pd)));
  return out_;
}

int16_t Pid::update_periods(int16_t setpoint, int16_t measurement, uint8_t ticks) {
  // ticks: whole periods since the last update, 1 on every normal tick (the fast path).

  const int16_t e = error16(setpoint, measurement);
  // The overflow bounds of P and I bite only for an error beyond the smaller of them: one
  // comparison for the usual error, both clamps beyond it.
  int16_t ep = e, ei = e;
  const uint16_t mag = e < 0 ? static_cast<uint16_t>(0u - static_cast<uint16_t>(e)) : static_cast<uint16_t>(e);  // 32768 too
  if (mag > static_cast<uint16_t>(e_lim_pi_)) {
    ep = clamp16(e, e_lim_p_);
    ei = clamp16(e, e_lim_i_);
  }

  // P
  int32_t pd = mul_gain(ep, kp_);

  // D on the measurement, so a setpoint step gives no kick. Skipped when Kd = 0 (current loop).
  if (has_d_) {
    // 2047 LSB per tick is beyond any joint speed (204 rad/s) and keeps dm·16 in 16 bits.
    int16_t dm = has_prev_ ? clamp16(sub_sat16(measurement, prev_meas_), 2047) : 0;
    if (ticks > 1) dm = div_small(dm, ticks);
    // d += (dm·16 - d) >> d_shift, the shift as a product by 2^(8 - d_shift); a difference
    // beyond 16 bits (the speed off its filtered value by more than 2047 LSB a tick) in 32.
    const int16_t x = static_cast<int16_t>(mulu16x8_lo16(static_cast<uint16_t>(dm), 16));
    int16_t diff;
    if (!d_alpha_q8_) {
      d_q4_ = x;
    } else if (!sub_overflows16(x, d_q4_, &diff)) {
      d_q4_ = static_cast<int16_t>(d_q4_ + mul16x8_hi16(diff, d_alpha_q8_));
    } else {
      d_q4_ = static_cast<int16_t>(d_q4_ + ((static_cast<int32_t>(x) - d_q4_) >> d_shift_));
    }
    pd -= mul_gain(d_clamp_ ? clamp16(d_q4_, d_lim_q4_) : d_q4_, kd_);
  }
  prev_meas_ = measurement;
  has_prev_ = true;
  pd_q16_ = pd;  // P and D each within ±2^29
  return integrate(ei, ticks);
}

int16_t Pid::restart_periods(int16_t output, int16_t setpoint, int16_t measurement, uint8_t ticks) {
  // preload(output, setpoint, measurement), then update_periods(setpoint, measurement, ticks):
  // the update would find the P term preload just computed and no change of the measurement (no
  // D), so only its integral step and its clamps are left to do. preload's lines written out
  // here: calling it from the joint's flattened update cost every tick ~120 cycles of registers.
  const int16_t e = error16(setpoint, measurement);
  prev_meas_ = measurement;
  has_prev_ = true;
  d_q4_ = 0;
  pd_q16_ = mul_gain(clamp16(e, e_lim_p_), kp_);
  track(output);
  return integrate(clamp16(e, e_lim_i_), ticks);
}

}  // namespace synhand
