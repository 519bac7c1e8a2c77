// torque_model.h — motor torque <-> current (thesis eq 5.5), deadzone/saturation (eq 5.6), and
// the TB9051FTG current-sense scaling.
//
// Units inside the firmware: torque int16 1e-4 N·m per LSB (= 0.1 mN·m, the protocol's unit,
// ±3.27 N·m), current int16 mA. The thesis states eq 5.5 in A and kgf·mm; that unit appears
// only in torque_k_from_eq55().
#pragma once
#include <stdint.h>

#include "core/control/fixed_point.h"

namespace synhand {

struct TorqueModelConfig {
  float i0_a;            // eq 5.5 intercept, A (no-load current): 0.12
  float k_a_per_nm;      // eq 5.5 slope, A per N·m: 6.2203 (= 0.061 A per kgf·mm)
  float deadzone_nm;     // eq 5.6: |τ| below this gives no drive: 0.01267
  float saturation_nm;   // eq 5.6: |τ| above this is clipped to it: 0.02852
};

// The protocol definition's defaults (the thesis' values, 5.2.3).
TorqueModelConfig torque_model_defaults();

// Eq 5.5 slope from the manufacturer's A per kgf·mm (1 kgf·mm = 9.80665e-3 N·m) to A per N·m.
inline float torque_k_from_eq55(float a_per_kgf_mm) { return a_per_kgf_mm / 9.80665e-3f; }

class TorqueModel {
 public:
  TorqueModel();
  void configure(const TorqueModelConfig& c);

  // Eq 5.6 on |τ| with the sign kept: 0 below the deadzone, τ between, ±saturation above.
  int16_t shape(int16_t tau) const;  // 1e-4 N·m in and out
  // Eq 5.5, signed like τ; exactly 0 for τ = 0 (a zero target must not drive the no-load
  // current, which would turn a free motor).
  int16_t current_for_torque(int16_t tau) const;  // 1e-4 N·m -> mA

  int16_t deadzone() const { return deadzone_; }      // 1e-4 N·m
  int16_t saturation() const { return saturation_; }  // 1e-4 N·m
  int16_t i0_ma() const { return i0_ma_; }

 private:
  int32_t slope_q16_;     // mA·2^-16 per 1e-4 N·m  (default 40765 = 0.62203 mA/LSB)
  int32_t tau_lim_;       // |τ| beyond which the product would overflow
  int16_t i0_ma_;
  int16_t deadzone_;
  int16_t saturation_;
};

// TB9051FTG current sense: 500 mV/A into the 10-bit ADC at AVCC = 5 V, so one count is
// 5000/1024/0.5 = 9.765625 mA exactly (625/64). Full scale 1023 counts = 9990 mA.
inline int16_t current_ma_from_adc(uint16_t counts) {
  return static_cast<int16_t>((static_cast<int32_t>(counts) * 625 + 32) >> 6);
}
// For the joint's current filter, Q6 counts: 625/2^6/2^6 = 10000/2^16, the high half of a 16x16
// product (65472·10000 < 2^32).
inline int16_t current_ma_from_adc_q6(uint16_t counts_q6) {
  return static_cast<int16_t>((mulu16x16(counts_q6, 10000u) + 32768u) >> 16);
}
uint16_t adc_counts_for_current_ma(int16_t ma);

}  // namespace synhand
