// test_servo_map.cpp — SG90 angle <-> pulse with calibration and limits; Fig. 18 couplings.
#include "doctest_include.h"

#include "core/control/servo_map.h"

using namespace synhand;

TEST_CASE("servo map: the boards' SG90 defaults, 500 µs at 0 rad, 2000 µs over π rad") {
  ServoMap m;  // protocol/synhand.toml: servo_us_zero 500, servo_us_per_rad 636.62, travel 0..π
  CHECK(m.pulse_for_angle(0) == 500);
  CHECK(m.pulse_for_angle(15708) == 1500);   // π/2: the middle of the travel
  CHECK(m.pulse_for_angle(31416) == 2500);   // π
  CHECK(m.pulse_for_angle(7854) == 1000);    // π/4
  CHECK(m.pulse_for_angle(10000) == 1137);   // 1 rad = 636.6 µs
  CHECK(m.angle_for_pulse(1137) == doctest::Approx(10000).epsilon(0.001));
  CHECK(m.angle_for_pulse(500) == 0);
  // beyond the travel: clamped
  CHECK(m.pulse_for_angle(32000) == 2500);
  CHECK(m.pulse_for_angle(-5000) == 500);
}

TEST_CASE("servo map: calibration offsets, reversal and pulse limits") {
  ServoCalibration c = servo_calibration_defaults();
  c.pulse_at_zero_us = 1400.0f;
  c.us_per_rad = -600.0f;
  c.pulse_min_us = 900;
  c.pulse_max_us = 2100;
  c.angle_min_rad = -1.0f;
  c.angle_max_rad = 2.0f;
  ServoMap m;
  m.configure(c);
  CHECK(m.pulse_for_angle(0) == 1400);
  CHECK(m.pulse_for_angle(5000) == 1100);   // reversed: +0.5 rad -> -300 µs
  CHECK(m.pulse_for_angle(20000) == 900);   // 200 µs would be below the pulse floor
  CHECK(m.pulse_for_angle(-20000) == 2000); // angle clamped to -1 rad first
  CHECK(m.angle_for_pulse(1100) == 5000);
}

TEST_CASE("servo map: medial/distal couplings of Fig. 18") {
  ServoMap m;
  CHECK(m.medial_angle(10000) == 4820);   // 0.482
  CHECK(m.distal_angle(10000) == 4480);   // 0.448
  CHECK(m.medial_angle(-10000) == -4820);
  CHECK(m.servo_angle_for_medial(4820) == doctest::Approx(10000).epsilon(0.001));
  // a medial target past what the servo can reach is clamped to the servo's travel (π)
  CHECK(m.servo_angle_for_medial(16000) == 31416);
}

TEST_CASE("servo map: every angle of the travel gives the nearest pulse of the calibration") {
  ServoMap m;  // the defaults: 500 µs at 0 rad, 636.62 µs/rad
  int worst = 0;
  for (int32_t a = 0; a <= 31416; ++a) {
    const double want = 500.0 + 636.62 * a * 1e-4;
    const int err = static_cast<int>(m.pulse_for_angle(static_cast<int16_t>(a))) - static_cast<int>(want + 0.5);
    if (err > worst || -err > worst) worst = err < 0 ? -err : err;
  }
  CHECK(worst <= 1);  // the slope in Q16: 0.25 µs at the end of the travel, then the rounding
}
