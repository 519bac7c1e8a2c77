// encoder_check.h — a driven motor that should be turning but whose encoder does not count.
//
// "Drive applied and no counts" alone is also what a finger pressing an object looks like
// (torque mode holds a stall on purpose). A stalled motor draws current in proportion to its
// drive (≈ stall current · |PWM|/1000), a freely turning one only its no-load current. So the
// check runs only while |I| is below half the stall current expected at the applied PWM: then
// the rotor must be turning, and counts must come. The same condition with no motor current
// at all (motor lead off) is reported too: either way the joint cannot be controlled.
// A burst of invalid quadrature transitions (both lines changed: noise, a loose connector)
// also faults.
#pragma once
#include <stdint.h>

#include "core/control/fixed_point.h"

#include "core/generated/protocol.h"

namespace synhand {

struct EncoderCheckConfig {
  int16_t pwm_threshold;     // ‰; protocol encoder_fault_pwm
  uint16_t time_ms;          // protocol encoder_fault_time
  uint16_t stall_current_ma; // motor current at stall: eq 5.5 at the protocol's stall_torque_nm
  uint16_t max_invalid;      // invalid transitions tolerated per check window (encoder_invalid_burst)
};

// Eq 5.5 (I = i0 + k·τ) at the gearmotor's stall torque, mA: what a stalled motor draws at full drive.
inline uint16_t stall_current_ma(float torque_i0_a, float torque_k_a_per_nm) {
  const float ma = (torque_i0_a + torque_k_a_per_nm * proto::kStallTorqueNm) * 1000.0f + 0.5f;
  return ma < 0.0f ? 0 : (ma > 65535.0f ? 65535 : static_cast<uint16_t>(ma));
}

// The protocol definition's defaults.
inline EncoderCheckConfig encoder_check_config_defaults() {
  EncoderCheckConfig c;
  c.pwm_threshold = static_cast<int16_t>(proto::kDefaultEncoderFaultPwm);
  c.time_ms = static_cast<uint16_t>(proto::kDefaultEncoderFaultTime * 1000.0f + 0.5f);
  c.stall_current_ma = stall_current_ma(proto::kDefaultTorqueI0, proto::kDefaultTorqueK);
  c.max_invalid = proto::kEncoderInvalidBurst;
  return c;
}

class EncoderCheck {
 public:
  EncoderCheck() : window_us_(0), timer_us_(0), time_us_(0), free_q16_(0), last_count_(0),
                   last_invalid_(0), pwm_thr_(1), max_invalid_(0), primed_(false), fault_(false) {
    configure(encoder_check_config_defaults());
  }

  void configure(const EncoderCheckConfig& c) {
    pwm_thr_ = c.pwm_threshold < 1 ? static_cast<int16_t>(1) : c.pwm_threshold;
    time_us_ = static_cast<uint32_t>(c.time_ms) * 1000ul;
    // Half the stall current per ‰ of drive, Q16: the tick then needs no division.
    free_q16_ = (static_cast<uint32_t>(c.stall_current_ma) * 65536ul + 1000ul) / 2000ul;
    max_invalid_ = c.max_invalid;
  }

  // Once per control tick with the applied PWM (‰), the filtered |I| and the raw encoder
  // readings. Returns true while the fault condition holds (the app latches it).
  bool update(int16_t pwm, int16_t current_abs_ma, int32_t count, uint16_t invalid, uint16_t dt_us) {
    if (!primed_) {
      last_count_ = count;
      last_invalid_ = invalid;
      primed_ = true;
    }
    const int16_t mag = pwm < 0 ? static_cast<int16_t>(-pwm) : pwm;
    // The multiply only when the drive is strong enough to matter.
    const bool should_turn =
        mag >= pwm_thr_ &&
        current_abs_ma < static_cast<int32_t>(static_cast<uint32_t>(mulu16x32(static_cast<uint16_t>(mag), static_cast<int32_t>(free_q16_))) >> 16);
    if (count != last_count_ || !should_turn) {
      timer_us_ = 0;
      last_count_ = count;
    } else {
      timer_us_ += dt_us;
      if (timer_us_ > time_us_) timer_us_ = time_us_;  // no wrap while the condition lasts
    }
    fault_ = timer_us_ >= time_us_;

    // Invalid transitions, counted per window of time_ms.
    window_us_ += dt_us;
    const uint16_t bad = static_cast<uint16_t>(invalid - last_invalid_);  // wraps with the counter
    if (bad > max_invalid_) fault_ = true;
    if (window_us_ >= time_us_) {
      window_us_ = 0;
      last_invalid_ = invalid;
    }
    return fault_;
  }

  bool fault() const { return fault_; }
  void reset() {
    primed_ = false;
    timer_us_ = 0;
    window_us_ = 0;
    fault_ = false;
  }

 private:
  uint32_t window_us_;
  uint32_t timer_us_;
  uint32_t time_us_;
  uint32_t free_q16_;  // mA·2^-16 per ‰ of drive (half the stall current per ‰: 2810/2000 -> 92095)
  int32_t last_count_;
  uint16_t last_invalid_;
  int16_t pwm_thr_;
  uint16_t max_invalid_;
  bool primed_;
  bool fault_;
};

}  // namespace synhand
