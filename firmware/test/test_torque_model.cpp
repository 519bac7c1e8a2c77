// test_torque_model.cpp — eq 5.5 and eq 5.6 against the thesis' numbers, and the ADC scaling.
#include "doctest_include.h"

#include "core/control/torque_model.h"

using namespace synhand;

TEST_CASE("torque model: eq 5.5 slope converted from A per kgf·mm") {
  CHECK(torque_k_from_eq55(0.061f) == doctest::Approx(6.2203f).epsilon(1e-4));
  TorqueModelConfig c = torque_model_defaults();
  CHECK(c.i0_a == doctest::Approx(0.12f));
  CHECK(c.deadzone_nm == doctest::Approx(0.01267f));
  CHECK(c.saturation_nm == doctest::Approx(0.02852f));
}

TEST_CASE("torque model: 0.328 kgf·mm = 3.22 mN·m -> 0.14 A (thesis 5.2.3)") {
  // The inverse (the telemetry's torque estimate) is the host's: tests/link/test_torque_estimate.py.
  TorqueModel m;
  // 3.22 mN·m = 32.2 LSB of 1e-4 N·m; 0.328 kgf·mm = 3.2166 mN·m
  CHECK(m.current_for_torque(32) == 140);
  // The float formula of eq 5.5 at 0.328 kgf·mm: 0.12 + 0.061·0.328 = 0.140008 A.
  const float tau_lsb = 0.328f * 9.80665f * 10.0f;  // kgf·mm -> 1e-4 N·m
  CHECK(m.current_for_torque(static_cast<int16_t>(tau_lsb + 0.5f)) == 140);
  // Sign kept, zero is zero (no no-load current for a zero target).
  CHECK(m.current_for_torque(-32) == -140);
  CHECK(m.current_for_torque(0) == 0);
}

TEST_CASE("torque model: agrees with the float eq 5.5 over the range") {
  TorqueModel m;
  for (int tau = 1; tau <= 3000; tau += 7) {
    const float i_ref = (0.12f + 6.2203f * tau * 1e-4f) * 1000.0f;
    const float got = m.current_for_torque(static_cast<int16_t>(tau));
    CHECK(got - i_ref <= 0.6f);  // rounding to whole mA, and the Q16 slope
    CHECK(i_ref - got <= 0.6f);
  }
}

TEST_CASE("torque model: eq 5.6 deadzone and saturation edges, both signs") {
  TorqueModel m;
  CHECK(m.deadzone() == 127);    // 12.67 mN·m at 0.1 mN·m resolution
  CHECK(m.saturation() == 285);  // 28.52 mN·m
  CHECK(m.shape(0) == 0);
  CHECK(m.shape(126) == 0);
  CHECK(m.shape(127) == 127);
  CHECK(m.shape(200) == 200);
  CHECK(m.shape(285) == 285);
  CHECK(m.shape(286) == 285);
  CHECK(m.shape(32767) == 285);
  CHECK(m.shape(-126) == 0);
  CHECK(m.shape(-127) == -127);
  CHECK(m.shape(-286) == -285);
  CHECK(m.shape(-32768) == -285);
  // The currents at the edges: 0.199 A and 0.297 A.
  CHECK(m.current_for_torque(127) == 199);
  CHECK(m.current_for_torque(285) == 297);
}

TEST_CASE("torque model: configurable coefficients") {
  TorqueModelConfig c;
  c.i0_a = 0.2f;
  c.k_a_per_nm = 10.0f;  // 1 mA per LSB
  c.deadzone_nm = 0.001f;
  c.saturation_nm = 0.1f;
  TorqueModel m;
  m.configure(c);
  CHECK(m.current_for_torque(500) == 700);
  CHECK(m.shape(9) == 0);
  CHECK(m.shape(10) == 10);
  CHECK(m.shape(2000) == 1000);
  // A huge slope saturates instead of overflowing.
  c.k_a_per_nm = 100.0f;
  m.configure(c);
  CHECK(m.current_for_torque(32767) == 32767);
  CHECK(m.current_for_torque(-32767) == -32767);
}

TEST_CASE("current sense: 500 mV/A into a 10-bit ADC at 5 V") {
  CHECK(current_ma_from_adc(0) == 0);
  CHECK(current_ma_from_adc(1) == 10);      // 9.77 mA
  CHECK(current_ma_from_adc(512) == 5000);  // 2.5 V
  CHECK(current_ma_from_adc(1023) == 9990);
  CHECK(adc_counts_for_current_ma(140) == 14);
  CHECK(adc_counts_for_current_ma(5000) == 512);
  CHECK(adc_counts_for_current_ma(20000) == 1023);
  CHECK(adc_counts_for_current_ma(-5) == 0);
  // Sub-count resolution from the joint filter's Q6 output: 14.33 counts = 140 mA.
  CHECK(current_ma_from_adc_q6(917) == 140);
  CHECK(current_ma_from_adc_q6(512u << 6) == 5000);
  // and on whole counts the same rounding as the plain conversion, for every count
  int differ = 0;
  for (uint16_t adc = 0; adc <= 1023; ++adc)
    if (current_ma_from_adc_q6(static_cast<uint16_t>(adc * 64u)) != current_ma_from_adc(adc)) ++differ;
  CHECK(differ == 0);
}
