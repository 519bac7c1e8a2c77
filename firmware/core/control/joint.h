// joint.h — one DC joint's controller: off, position or torque mode, its limits, and the state
// telemetry reports.
//
// position mode: encoder counts -> position (1e-4 rad) -> PID -> PWM ‰.
// torque mode:   torque target (1e-4 N·m) -> eq 5.6 deadzone/saturation -> eq 5.5 current
//                target (mA) -> current PID on the filtered |I| -> PWM ‰ in the target's
//                direction. The TB9051FTG reports |I| only, so the loop regulates the
//                magnitude (output 0..pwm_limit) and the commanded direction gives the sign.
// Every mode: a current foldback (an integrator that lowers the PWM ceiling while |I| is above
// the regulated level: thermal derate or the safe-hold cap), a soft stop beyond the position
// limits (PWM that would drive further out is replaced by a push back proportional to the
// overshoot), the PWM limit. Mode switches are bumpless: the new loop starts from the PWM
// the old one applied. Time comes in with each tick; nothing here reads a clock.
#pragma once
#include <stdint.h>

#include "core/control/filter.h"
#include "core/control/pid.h"
#include "core/control/torque_model.h"

namespace synhand {

// Values of the protocol's Mode.
enum JointMode : uint8_t { JOINT_OFF = 0, JOINT_POSITION = 1, JOINT_TORQUE = 2 };

enum JointFlag : uint8_t {
  JOINT_FLAG_AT_LIMIT = 1 << 0,         // beyond a position limit: the soft stop acts
  JOINT_FLAG_CURRENT_LIMITED = 1 << 1,  // foldback or cap lowered what the loop asked for
  JOINT_FLAG_OVERCURRENT = 1 << 2,      // filtered |I| above current_limit (the app latches it)
  JOINT_FLAG_TORQUE_SHAPED = 1 << 3,    // eq 5.6 changed the torque target
  JOINT_FLAG_PWM_SATURATED = 1 << 4,    // output at the PWM limit
};

static const int16_t kPwmPermille = 1000;  // full duty, the unit of Hal::motor_set
static const uint16_t kNoCurrentCap = 0xFFFF;

struct JointConfig {
  float counts_per_rad;      // encoder x4 counts per joint rad; negative if it counts backwards
  bool motor_reversed;       // positive PWM turns the joint towards negative angles
  float pos_min_rad;         // limits: targets are clamped, the soft stop acts beyond them
  float pos_max_rad;
  float pos_kp;              // ‰ per rad
  float pos_ki;              // ‰ per (rad·s)
  float pos_kd;              // ‰·s per rad, on the measurement
  float cur_kp;              // ‰ per A
  float cur_ki;              // ‰ per (A·s)
  float current_limit_a;     // filtered |I| above this raises JOINT_FLAG_OVERCURRENT
  float current_regulate_a;  // the foldback holds |I| at or below this (0: 7/8 of the limit)
  float foldback_gain;       // ‰ per (A·s): how fast the PWM ceiling follows a current excess
  float soft_stop_gain;      // ‰ per rad beyond a limit
  float pos_deadband_counts; // |error| up to this many encoder counts is no error (0.6): a
                             // target between two counts is held at the nearer one instead of
                             // hunting between them
  int16_t pwm_limit;         // ‰, 0..1000
  uint8_t current_filter;    // FilterKindId
  uint8_t current_filter_len;  // samples (moving average) or 1/alpha (IIR)
  uint8_t pos_d_shift;       // position PID derivative low-pass, alpha = 2^-shift per tick
  uint16_t dt_nominal_us;    // control period
  TorqueModelConfig torque;
};

JointConfig joint_config_defaults();

struct JointInput {
  int32_t encoder_count;    // x4 counts (Hal::encoder_count)
  uint16_t current_adc;     // 0..1023 (Hal::adc_current)
  uint16_t dt_us;           // since the previous tick (Scheduler::dt_us)
  uint16_t current_cap_ma;  // thermal derate (ThermalModel::current_cap_ma), kNoCurrentCap = none
};

class Joint {
 public:
  Joint();
  // Converts the float config once. Keeps the mode and the loop states.
  void configure(const JointConfig& c);

  // Bumpless. Entering position mode holds the present position: send targets after it.
  void set_mode(uint8_t mode);
  // Clamped to the position limits; returns the target kept.
  int16_t set_position_target(int16_t target);  // 1e-4 rad
  void set_torque_target(int16_t tau);          // 1e-4 N·m at the motor shaft
  // Extra current ceiling on top of the config and the thermal cap (the link-loss safe hold).
  void set_current_cap(uint16_t ma) {
    cap_ma_ = ma;
    regulate_capped_ma_ = cap_ma_ < static_cast<uint16_t>(regulate_ma_) ? static_cast<int16_t>(cap_ma_) : regulate_ma_;
  }
  // Declares that the joint is at `pos` when the encoder reads `encoder_count` (homing,
  // journal restore).
  void set_position(int16_t pos, int32_t encoder_count);

  // One control tick; returns the PWM ‰ for Hal::motor_set (motor polarity applied).
  int16_t update(const JointInput& in);
  // The same tick by the path that handles every case. On the AVR update() does the usual tick in
  // assembly and hands every other to this one (firmware/avr/joint_update.S); both give the same
  // state and output, which firmware/test/avr/joint_check.cpp checks on the chip.
  int16_t update_general(const JointInput& in);

  // ---- state for telemetry and the safety modules ----
  uint8_t mode() const { return mode_; }
  uint8_t flags() const { return flags_; }
  // 1e-4 rad, saturated at ±3.2767 rad (the protocol's int16). Encoders of up to 10000
  // counts/rad reach the full range; finer ones ±32767 counts from the zero.
  int16_t position() const { return pos_; }
  int16_t current_ma() const;                       // filtered, signed by the drive direction
  int16_t current_abs_ma() const { return i_abs_ma_; }
  int16_t pwm() const { return pwm_; }              // ‰, joint direction (before motor polarity)
  int16_t position_target() const { return target_pos_; }
  // pos_min/pos_max of the config in 1e-4 rad, rounded: the targets set_position_target keeps.
  int16_t position_min() const { return pos_min_; }
  int16_t position_max() const { return pos_max_; }
  int16_t torque_target() const { return target_tau_; }
  int16_t current_target_ma() const { return i_target_ma_; }  // torque mode, signed
  const TorqueModel& torque_model() const { return torque_; }

 private:
  int16_t measure_position(int32_t count) const;
  int16_t run_torque(uint8_t periods, int16_t regulate_ma);
  // steady_ from the state the usual tick needs (firmware/avr/joint_update.S): measured, no hold
  // pending, the filter the IIR and primed, position mode or the torque loop driving on; and
  // whether the foldback ceiling is at the PWM limit (then, with |I| below its level, the
  // foldback has nothing to do). Called wherever that state changes; the assembly keeps bit 1.
  void refresh_steady();

  friend struct JointLayout;  // firmware/avr/joint_layout.cpp: the fields joint_update.S reads

  // Member order matters on the AVR: loads reach 63 bytes past the object's address in one
  // instruction, so the per-tick state comes first and the filter's ring last.
  // state
  int32_t cap_q16_;        // foldback PWM ceiling, ‰·2^-16
  int16_t pos_;            // 1e-4 rad
  int16_t target_pos_;     // 1e-4 rad
  int16_t target_tau_;     // 1e-4 N·m
  int16_t shaped_tau_;     // after eq 5.6
  int16_t tau_current_ma_; // eq 5.5 of |shaped_tau_|
  int16_t i_target_ma_;
  int16_t i_abs_ma_;
  int16_t pwm_;
  uint16_t cap_ma_;
  int8_t dir_;             // torque mode drive direction: -1, 0, +1
  uint8_t mode_;
  uint8_t flags_;
  bool primed_;            // a first update has measured the position
  bool hold_pending_;      // position mode entered before any measurement: hold at the first
  bool transfer_;          // the next torque-mode update starts bumplessly
  uint8_t steady_;         // bit 0: the next tick may be the usual one; bit 1: and the foldback
                           // ceiling is at the PWM limit (refresh_steady)

  // fixed-point config
  int32_t zero_count_;         // encoder count at the zero (plus zero_frac_)
  int32_t pos_per_count_q16_;  // 1e-4 rad·2^-16 per count (default 4399424 = 67.13)
  int16_t count_lim_;          // |count - zero| beyond which the position saturates
  int16_t zero_frac_;          // 1e-4 rad: the sub-count part of a declared position
  int16_t pos_min_, pos_max_;  // 1e-4 rad
  int16_t fold_q16_;           // ‰·2^-16 per mA per tick (default 655)
  int16_t soft_q8_;            // ‰·2^-8 per 1e-4 rad
  int16_t deadband_;           // 1e-4 rad
  int16_t limit_ma_;
  int16_t regulate_ma_;
  int16_t regulate_capped_ma_;  // regulate_ma_ under cap_ma_: the tick takes only the thermal cap's minimum
  int16_t pwm_limit_;
  uint16_t dt_nom_us_;
  bool reversed_;
  float counts_per_lsb_;       // counts per 1e-4 rad, for set_position only

  Pid pos_pid_;
  Pid cur_pid_;
  TorqueModel torque_;
  CurrentFilter filter_;       // last: its 128-byte ring
};

}  // namespace synhand
