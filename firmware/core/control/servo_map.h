// servo_map.h — SG90 servo angle <-> pulse width, and the PIP/DIP couplings of Fig. 18.
//
// The servo pulls the medial and distal phalanges through Kevlar threads; the thesis measured
// θ_medial = 0.482 θ_sp and θ_distal = 0.448 θ_sp (arc lengths on r_m = 8.82 mm and
// r_d = 10.09 mm). Angles are int16 1e-4 rad per LSB (±3.27 rad), pulses µs.
#pragma once
#include <stdint.h>

namespace synhand {

struct ServoCalibration {
  float pulse_at_zero_us;  // pulse at 0 rad (protocol servo_us_zero)
  float us_per_rad;        // protocol servo_us_per_rad (SG90: 2000 µs over π rad); negative reverses
  uint16_t pulse_min_us;   // never command outside the servo's travel (protocol servo_pulse_min_us)
  uint16_t pulse_max_us;
  float angle_min_rad;     // limits of the servo angle θ_sp: 0 .. protocol servo_travel_rad
  float angle_max_rad;
  float medial_ratio;      // 0.482: θ_medial / θ_sp
  float distal_ratio;      // 0.448: θ_distal / θ_sp
};

ServoCalibration servo_calibration_defaults();

class ServoMap {
 public:
  ServoMap();
  void configure(const ServoCalibration& c);

  // Clamps to the angle limits, then to the pulse limits.
  uint16_t pulse_for_angle(int16_t angle) const;
  // The angle a pulse commands (for reporting what was sent).
  int16_t angle_for_pulse(uint16_t pulse_us) const;
  int16_t clamp_angle(int16_t angle) const;

  int16_t medial_angle(int16_t servo_angle) const;   // 1e-4 rad
  int16_t distal_angle(int16_t servo_angle) const;   // 1e-4 rad
  // The servo angle that puts the medial joint at `medial` (targets given per joint).
  int16_t servo_angle_for_medial(int16_t medial) const;

 private:
  int32_t us_per_lsb_q16_;  // µs·2^-16 per 1e-4 rad (default 4172 = 0.063662 µs)
  int32_t lsb_per_us_q8_;   // 1e-4 rad·2^-8 per µs (default 4021 = 15.708)
  int32_t zero_us_q4_;      // µs·2^-4
  int16_t zero_us_;         // its whole µs, and below them its fraction in µs·2^-16
  int32_t zero_frac_q16_;
  int16_t angle_min_, angle_max_;
  uint16_t pulse_min_, pulse_max_;
  int16_t medial_q15_;      // 0.482 -> 15794
  int16_t distal_q15_;      // 0.448 -> 14680
  int32_t inv_medial_q12_;  // 1/0.482 -> 8498
};

}  // namespace synhand
