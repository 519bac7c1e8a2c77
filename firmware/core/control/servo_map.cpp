// servo_map.cpp — servo calibration converted to fixed point once; per-call cost is a multiply.
#include "core/control/servo_map.h"

#include "core/control/fixed_point.h"
#include "core/generated/protocol.h"

namespace synhand {

ServoCalibration servo_calibration_defaults() {
  // protocol/synhand.toml: servo_us_zero, servo_us_per_rad, the SG90's pulse range and travel.
  ServoCalibration c;
  c.pulse_at_zero_us = proto::kDefaultServoUsZero;
  c.us_per_rad = proto::kDefaultServoUsPerRad;
  c.pulse_min_us = proto::kServoPulseMinUs;
  c.pulse_max_us = proto::kServoPulseMaxUs;
  c.angle_min_rad = 0.0f;  // the travel starts at the pulse of 0 rad
  c.angle_max_rad = proto::kServoTravelRad;
  c.medial_ratio = 0.482f;
  c.distal_ratio = 0.448f;
  return c;
}

ServoMap::ServoMap() { configure(servo_calibration_defaults()); }

void ServoMap::configure(const ServoCalibration& c) {
  const float us_per_lsb = c.us_per_rad * 1e-4f;
  // Bounds keep angle·slope within int32: |slope| <= 1 µs per 1e-4 rad (10000 µs/rad), and
  // the inverse for slopes of at least 78 µs/rad (the SG90 is 637).
  // (0.75 µs per 1e-4 rad, 7500 µs/rad, is far past any servo; it keeps pulse_for_angle's sum in 32 bits.)
  us_per_lsb_q16_ = round_sat32(us_per_lsb * 65536.0f, -49152, 49152);
  if (us_per_lsb_q16_ == 0) us_per_lsb_q16_ = 1;
  lsb_per_us_q8_ = round_sat32(256.0f / (static_cast<float>(us_per_lsb_q16_) / 65536.0f), -32767, 32767);
  zero_us_q4_ = round_sat32(c.pulse_at_zero_us * 16.0f, 0, 32767L * 16);
  zero_us_ = static_cast<int16_t>(zero_us_q4_ >> 4);
  zero_frac_q16_ = (zero_us_q4_ & 15) * 4096L;
  angle_min_ = sat16(round_sat32(c.angle_min_rad * 1e4f, -32767, 32767));
  angle_max_ = sat16(round_sat32(c.angle_max_rad * 1e4f, -32767, 32767));
  if (angle_max_ < angle_min_) angle_max_ = angle_min_;
  pulse_min_ = c.pulse_min_us;
  pulse_max_ = c.pulse_max_us < c.pulse_min_us ? c.pulse_min_us : c.pulse_max_us;
  medial_q15_ = static_cast<int16_t>(round_sat32(c.medial_ratio * 32768.0f, 0, 32767));
  distal_q15_ = static_cast<int16_t>(round_sat32(c.distal_ratio * 32768.0f, 0, 32767));
  inv_medial_q12_ = c.medial_ratio > 0.0625f ? round_sat32(4096.0f / c.medial_ratio, 0, 65535) : 65535;
}

int16_t ServoMap::clamp_angle(int16_t angle) const {
  return angle < angle_min_ ? angle_min_ : (angle > angle_max_ ? angle_max_ : angle);
}

uint16_t ServoMap::pulse_for_angle(int16_t angle) const {
  // µs = zero + angle · µs_per_lsb, rounded once: a 16x32 multiply and a shift by two whole bytes
  // (shifts by 12 and by 4 bits were loops on the AVR, about 0.25 k cycles a servo).
  const int32_t r = mul16x32(clamp_angle(angle), us_per_lsb_q16_) + zero_frac_q16_ + 0x8000L;  // |.| < 2^31
  const int32_t us = zero_us_ + (r >> 16);
  return static_cast<uint16_t>(us < pulse_min_ ? pulse_min_ : (us > pulse_max_ ? pulse_max_ : us));
}

int16_t ServoMap::angle_for_pulse(uint16_t pulse_us) const {
  const int32_t d_q4 = clamp32((static_cast<int32_t>(pulse_us) << 4) - zero_us_q4_, -65535, 65535);
  return sat16((d_q4 * lsb_per_us_q8_ + 2048) >> 12);
}

int16_t ServoMap::medial_angle(int16_t servo_angle) const {
  return static_cast<int16_t>((static_cast<int32_t>(servo_angle) * medial_q15_ + 0x4000L) >> 15);
}

int16_t ServoMap::distal_angle(int16_t servo_angle) const {
  return static_cast<int16_t>((static_cast<int32_t>(servo_angle) * distal_q15_ + 0x4000L) >> 15);
}

int16_t ServoMap::servo_angle_for_medial(int16_t medial) const {
  return clamp_angle(sat16((static_cast<int32_t>(medial) * inv_medial_q12_ + 2048) >> 12));
}

}  // namespace synhand
