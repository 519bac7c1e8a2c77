// joint.cpp — the DC joint controller; the signal path and the limits are described in joint.h.
// The tick path keeps positions and currents in 16 bits: on the AVR every 32-bit temporary
// costs register spills, and the protocol's positions are int16 anyway.
#include "core/control/joint.h"

#include "core/control/fixed_point.h"
#include "core/generated/protocol.h"

namespace synhand {

namespace {
inline int16_t clamp16(int16_t v, int16_t lo, int16_t hi) { return v < lo ? lo : (v > hi ? hi : v); }
}  // namespace

JointConfig joint_config_defaults() {
  // What the protocol definition gives a board with an empty EEPROM (protocol/synhand.toml), and
  // below it what only the firmware knows.
  JointConfig c;
  c.counts_per_rad = proto::kDefaultCountsPerRad;
  c.motor_reversed = false;
  c.pos_min_rad = proto::kDefaultPosMin;
  c.pos_max_rad = proto::kDefaultPosMax;
  c.pos_kp = proto::kDefaultPosKp;
  c.pos_ki = proto::kDefaultPosKi;
  c.pos_kd = proto::kDefaultPosKd;
  c.cur_kp = proto::kDefaultCurKp;
  c.cur_ki = proto::kDefaultCurKi;
  c.current_limit_a = proto::kDefaultCurrentLimit;
  c.current_filter = static_cast<uint8_t>(proto::kDefaultCurrentFilter);
  c.current_filter_len = static_cast<uint8_t>(proto::kDefaultCurrentFilterLen);
  c.dt_nominal_us = 1000000u / proto::kControlRateHz;
  c.current_regulate_a = 0.0f;  // 7/8 of the limit: 1.4 A
  c.foldback_gain = 10000.0f;   // crossover ~28 rad/s on a stalled motor (~2.8 mA per ‰)
  c.soft_stop_gain = 20000.0f;  // full push back 0.05 rad past a limit
  c.pos_deadband_counts = 0.6f;
  c.pwm_limit = kPwmPermille;
  c.pos_d_shift = 2;
  c.torque = torque_model_defaults();
  return c;
}

Joint::Joint()
    : cap_q16_(static_cast<int32_t>(kPwmPermille) << 16), pos_(0), target_pos_(0),
      target_tau_(0), shaped_tau_(0), tau_current_ma_(0), i_target_ma_(0), i_abs_ma_(0), pwm_(0), cap_ma_(kNoCurrentCap), dir_(0), mode_(JOINT_OFF),
      flags_(0), primed_(false), hold_pending_(false), transfer_(false), steady_(0), zero_count_(0), pos_per_count_q16_(65536),
      count_lim_(32767), zero_frac_(0), pos_min_(-16000), pos_max_(16000), fold_q16_(0), soft_q8_(0), deadband_(0),
      limit_ma_(1600), regulate_ma_(1400), regulate_capped_ma_(1400), pwm_limit_(kPwmPermille), dt_nom_us_(1000), reversed_(false),
      counts_per_lsb_(1.0f) {
  configure(joint_config_defaults());
}

void Joint::configure(const JointConfig& c) {
  dt_nom_us_ = c.dt_nominal_us ? c.dt_nominal_us : 1000;
  pwm_limit_ = static_cast<int16_t>(clamp32(c.pwm_limit, 0, kPwmPermille));

  float cpr = c.counts_per_rad;
  if (cpr > -1e-3f && cpr < 1e-3f) cpr = 1.0f;
  const float acpr = cpr < 0 ? -cpr : cpr;
  counts_per_lsb_ = cpr * 1e-4f;
  pos_per_count_q16_ = round_sat32(1e4f / cpr * 65536.0f, -0x7FFFFFFFL, 0x7FFFFFFFL);
  if (pos_per_count_q16_ == 0) pos_per_count_q16_ = 1;
  // Beyond ±3.27 rad the product would overflow, and the position is int16 anyway.
  const int32_t lim = (0x7FFFFFFFL - 0x8000L) / abs32(pos_per_count_q16_);
  count_lim_ = static_cast<int16_t>(lim > 32767 ? 32767 : lim);

  pos_min_ = sat16(round_sat32(c.pos_min_rad * 1e4f, -32767, 32767));
  pos_max_ = sat16(round_sat32(c.pos_max_rad * 1e4f, -32767, 32767));
  if (pos_max_ < pos_min_) pos_max_ = pos_min_;
  target_pos_ = clamp16(target_pos_, pos_min_, pos_max_);

  PidGains pg;
  pg.kp = c.pos_kp * 1e-4f;  // per rad -> per 1e-4 rad
  pg.ki = c.pos_ki * 1e-4f;
  pg.kd = c.pos_kd * 1e-4f;
  pg.out_min = static_cast<int16_t>(-pwm_limit_);
  pg.out_max = pwm_limit_;
  pg.d_shift = c.pos_d_shift;
  pos_pid_.configure(pg, dt_nom_us_);

  PidGains cg;
  cg.kp = c.cur_kp * 1e-3f;  // per A -> per mA
  cg.ki = c.cur_ki * 1e-3f;
  cg.kd = 0.0f;              // the filtered current is too slow and coarse to differentiate
  cg.out_min = 0;            // magnitude loop, see joint.h
  cg.out_max = pwm_limit_;
  cg.d_shift = 0;
  cur_pid_.configure(cg, dt_nom_us_);

  filter_.configure(c.current_filter, c.current_filter_len);
  torque_.configure(c.torque);
  set_torque_target(target_tau_);  // the model may have changed

  limit_ma_ = static_cast<int16_t>(round_sat32(c.current_limit_a * 1000.0f, 0, 10000));
  const float reg = c.current_regulate_a > 0.0f ? c.current_regulate_a : c.current_limit_a * 0.875f;
  regulate_ma_ = static_cast<int16_t>(round_sat32(reg * 1000.0f, 0, limit_ma_));
  set_current_cap(cap_ma_);
  // ‰/(A·s) -> ‰·2^-16 per mA per tick
  fold_q16_ = static_cast<int16_t>(round_sat32(
      c.foldback_gain * 1e-3f * static_cast<float>(dt_nom_us_) * 1e-6f * 65536.0f, 0, 32767));
  soft_q8_ = static_cast<int16_t>(round_sat32(c.soft_stop_gain * 1e-4f * 256.0f, 0, 32767));
  deadband_ = static_cast<int16_t>(round_sat32(c.pos_deadband_counts * 1e4f / acpr, 0, 32767));
  reversed_ = c.motor_reversed;
  cap_q16_ = clamp32(cap_q16_, 0, static_cast<int32_t>(pwm_limit_) << 16);
  refresh_steady();
}

void Joint::refresh_steady() {
  bool s = primed_ && !hold_pending_ && filter_.iir_ready();
  if (mode_ == JOINT_TORQUE) s = s && !transfer_ && ((dir_ > 0 && shaped_tau_ > 0) || (dir_ < 0 && shaped_tau_ < 0));
  else s = s && mode_ == JOINT_POSITION;
  steady_ = !s ? 0 : (cap_q16_ == static_cast<int32_t>(pwm_limit_) * 65536L ? 3 : 1);
}

void Joint::set_mode(uint8_t mode) {
  if (mode != JOINT_POSITION && mode != JOINT_TORQUE) mode = JOINT_OFF;
  if (mode == mode_) return;
  mode_ = mode;
  if (mode == JOINT_OFF) {
    pos_pid_.reset();
    cur_pid_.reset();
    pwm_ = 0;
    dir_ = 0;
    transfer_ = false;
    refresh_steady();
    return;
  }
  if (mode == JOINT_POSITION) {
    target_pos_ = clamp16(pos_, pos_min_, pos_max_);
    pos_pid_.preload(pwm_, target_pos_, pos_);
    hold_pending_ = !primed_;
    transfer_ = false;
  } else {
    transfer_ = true;  // direction known only once the torque target is shaped
  }
  refresh_steady();
}

int16_t Joint::set_position_target(int16_t target) {
  target_pos_ = clamp16(target, pos_min_, pos_max_);
  hold_pending_ = false;
  refresh_steady();
  return target_pos_;
}

void Joint::set_torque_target(int16_t tau) {
  // Eq 5.6 and eq 5.5 once per target, not once per tick.
  target_tau_ = tau;
  shaped_tau_ = torque_.shape(tau);
  tau_current_ma_ = torque_.current_for_torque(shaped_tau_ < 0 ? static_cast<int16_t>(-shaped_tau_) : shaped_tau_);
  refresh_steady();
}

void Joint::set_position(int16_t pos, int32_t encoder_count) {
  const float c = static_cast<float>(pos) * counts_per_lsb_;
  zero_count_ = encoder_count - round_sat32(c, -(1L << 30), 1L << 30);
  zero_frac_ = 0;
  zero_frac_ = static_cast<int16_t>(pos - measure_position(encoder_count));  // within half a count
  pos_ = measure_position(encoder_count);
  primed_ = true;
  hold_pending_ = false;
  if (mode_ == JOINT_POSITION) {
    target_pos_ = clamp16(pos_, pos_min_, pos_max_);
    pos_pid_.preload(pwm_, target_pos_, pos_);
  }
  refresh_steady();
}

SYNHAND_ALWAYS_INLINE int16_t Joint::measure_position(int32_t count) const {
  const int32_t dc32 = count - zero_count_;  // a 32-bit encoder count never comes near its wrap
  // Saturated to ±count_lim_ in 16 bits when it fits them (its upper half the sign of its lower).
  int16_t dc = static_cast<int16_t>(dc32);
  const int16_t upper = static_cast<int16_t>(dc32 >> 16);
  if (upper != (dc < 0 ? -1 : 0)) dc = upper < 0 ? static_cast<int16_t>(-count_lim_) : count_lim_;
  else if (dc > count_lim_) dc = count_lim_;
  else if (dc < static_cast<int16_t>(-count_lim_)) dc = static_cast<int16_t>(-count_lim_);
  const int32_t p = mul16x32(dc, pos_per_count_q16_);
  return add_sat16(static_cast<int16_t>((p + 0x8000L) >> 16), zero_frac_);  // |p| < 2^31 - 2^15: no wrap
}

int16_t Joint::current_ma() const { return pwm_ < 0 ? static_cast<int16_t>(-i_abs_ma_) : i_abs_ma_; }

int16_t Joint::run_torque(uint8_t periods, int16_t regulate_ma) {
  const int16_t tau = shaped_tau_;
  if (tau != target_tau_) flags_ |= JOINT_FLAG_TORQUE_SHAPED;
  const int8_t dir = tau > 0 ? 1 : (tau < 0 ? -1 : 0);
  if (dir == 0) {
    // Below the deadzone: no drive at all, and the next torque starts from rest.
    cur_pid_.reset();
    dir_ = 0;
    transfer_ = false;
    i_target_ma_ = 0;
    return 0;
  }
  int16_t i_t = tau_current_ma_;
  if (i_t > regulate_ma) {
    i_t = regulate_ma;
    flags_ |= JOINT_FLAG_CURRENT_LIMITED;
  }
  i_target_ma_ = dir > 0 ? i_t : static_cast<int16_t>(-i_t);
  int16_t mag;
  if (transfer_ || dir != dir_) {
    // Continue from the PWM applied if it already pushed this way; otherwise start from 0
    // (a reversal must not apply the old magnitude the other way round). Preload and update
    // in one (restart_periods): a reversal of all four joints is the fingers' dearest tick.
    const bool same = (dir > 0 && pwm_ > 0) || (dir < 0 && pwm_ < 0);
    mag = cur_pid_.restart_periods(same ? static_cast<int16_t>(dir > 0 ? pwm_ : -pwm_) : 0, i_t, i_abs_ma_, periods);
    transfer_ = false;
    dir_ = dir;
  } else {
    mag = cur_pid_.update_periods(i_t, i_abs_ma_, periods);
  }
  return dir > 0 ? mag : static_cast<int16_t>(-mag);
}

#if !defined(__AVR__)
// On the AVR, firmware/avr/joint_update.S: the usual tick in assembly, every other tick here.
int16_t Joint::update(const JointInput& in) { return update_general(in); }
#endif

// Without GCC's tree loop optimisations: its few loops (a late tick's periods) gain nothing from
// them, and the registers they take cost the rest of the update ~25 cycles (tools/bench board).
SYNHAND_FLATTEN SYNHAND_NOINLINE SYNHAND_NO_LOOP_OPT int16_t Joint::update_general(const JointInput& in) {
  uint8_t flags = 0;  // a local: one store at the end instead of a read-modify-write each
  const uint8_t n = periods_in(in.dt_us, dt_nom_us_, Pid::kMaxCatchUpTicks);

  // ---- measure ----
  // (No velocity estimate here: nothing on the board uses one, the position PID filters its
  // own derivative, and the host differentiates the positions it records.)
  pos_ = measure_position(in.encoder_count);
  primed_ = true;
  if (hold_pending_) {
    target_pos_ = clamp16(pos_, pos_min_, pos_max_);
    hold_pending_ = false;
  }

  i_abs_ma_ = current_ma_from_adc_q6(filter_.step(in.current_adc));
  if (i_abs_ma_ > limit_ma_) flags |= JOINT_FLAG_OVERCURRENT;

  int16_t regulate = regulate_capped_ma_;
  if (in.current_cap_ma < static_cast<uint16_t>(regulate)) regulate = static_cast<int16_t>(in.current_cap_ma);

  if (mode_ == JOINT_OFF) {
    flags_ = flags;
    pwm_ = 0;
    cap_q16_ = static_cast<int32_t>(pwm_limit_) << 16;
    refresh_steady();
    return 0;
  }

  // ---- the loop of the mode ----
  int16_t out;
  if (mode_ == JOINT_POSITION) {
    // Inside the deadband the loop sees no error: the integrator keeps what holds the joint.
    const int16_t e = sub_sat16(target_pos_, pos_);
    const int16_t sp = (e <= deadband_ && e >= static_cast<int16_t>(-deadband_)) ? pos_ : target_pos_;
    out = pos_pid_.update_periods(sp, pos_, n);
  } else {
    flags_ = flags;
    out = run_torque(n, regulate);  // adds its own flags
    flags = flags_;
  }
  const int16_t asked = out;

  // ---- soft stop: past a limit, drive further out becomes a proportional push back ----
  if (pos_ > pos_max_ || pos_ < pos_min_) {
    flags |= JOINT_FLAG_AT_LIMIT;
    const bool high = pos_ > pos_max_;
    const int32_t over = high ? static_cast<int32_t>(pos_) - pos_max_ : static_cast<int32_t>(pos_min_) - pos_;
    const int16_t push = static_cast<int16_t>(clamp32((clamp32(over, 0, 32767) * soft_q8_ + 128) >> 8, 0, pwm_limit_));
    if (high && out > -push) out = static_cast<int16_t>(-push);
    if (!high && out < push) out = push;
  }

  // ---- current foldback: the PWM ceiling integrates (regulated level - |I|). Applied last,
  // so nothing exceeds it: a tripped motor gets no drive, not even to push back. ----
  int16_t cap;
  if (regulate <= 0) {
    cap_q16_ = 0;
    cap = 0;
  } else {
    const int16_t over = static_cast<int16_t>(regulate - i_abs_ma_);  // both within 0..10000
    cap = static_cast<int16_t>(cap_q16_ >> 16);
    // Below the regulated level with the ceiling at the PWM limit (the usual state), the step
    // would only be clamped back: nothing to do.
    if (over < 0 || cap != pwm_limit_ || static_cast<uint16_t>(cap_q16_) != 0) {
      if (over < 0) {
        // Above the regulated level the ceiling starts from the drive applied, not from where
        // it stood (up to the PWM limit while the current was lower): otherwise it spends
        // ~100 ms coming down before it limits anything, with the current past the limit.
        const int16_t applied = pwm_ < 0 ? static_cast<int16_t>(-pwm_) : pwm_;
        if (cap > applied) cap_q16_ = static_cast<int32_t>(applied) << 16;
      }
      int32_t step = mul16x16su(over, static_cast<uint16_t>(fold_q16_));
      if (n != 1) step = mul_small(step, n);
      cap_q16_ = clamp32(cap_q16_ + step, 0, static_cast<int32_t>(pwm_limit_) << 16);
      cap = static_cast<int16_t>(cap_q16_ >> 16);
    }
  }
  if (out > cap) {
    out = cap;
    flags |= JOINT_FLAG_CURRENT_LIMITED;
  } else if (out < -cap) {
    out = static_cast<int16_t>(-cap);
    flags |= JOINT_FLAG_CURRENT_LIMITED;
  }

  if (out >= pwm_limit_ || out <= -pwm_limit_) flags |= JOINT_FLAG_PWM_SATURATED;

  // The loops must know what was applied, or their integrators wind up behind the limits.
  if (out != asked) {
    if (mode_ == JOINT_POSITION) {
      pos_pid_.track(out);
    } else if (dir_ != 0) {
      const int16_t along = dir_ > 0 ? out : static_cast<int16_t>(-out);
      cur_pid_.track(along > 0 ? along : 0);
    }
  }

  flags_ = flags;
  pwm_ = out;
  refresh_steady();
  return reversed_ ? static_cast<int16_t>(-out) : out;
}

}  // namespace synhand
