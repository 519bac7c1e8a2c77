// torque_model.cpp — eq 5.5/5.6 in fixed point; converted from the float config once.
#include "core/control/torque_model.h"

#include "core/control/fixed_point.h"
#include "core/generated/protocol.h"

namespace synhand {

TorqueModelConfig torque_model_defaults() {
  // protocol/synhand.toml: torque_i0, torque_k (0.061 A per kgf·mm, eq 5.5), eq 5.6's band.
  TorqueModelConfig c;
  c.i0_a = proto::kDefaultTorqueI0;
  c.k_a_per_nm = proto::kDefaultTorqueK;
  c.deadzone_nm = proto::kDefaultTorqueDeadzone;
  c.saturation_nm = proto::kDefaultTorqueSaturation;
  return c;
}

TorqueModel::TorqueModel() { configure(torque_model_defaults()); }

void TorqueModel::configure(const TorqueModelConfig& c) {
  // mA per 1e-4 N·m = k [A/(N·m)] · 1000 mA/A · 1e-4 N·m
  const float slope = c.k_a_per_nm * 0.1f;
  slope_q16_ = round_sat32(slope * 65536.0f, 1, 1L << 26);
  tau_lim_ = (0x7FFFFFFFL - 0x8000L) / slope_q16_;
  i0_ma_ = static_cast<int16_t>(round_sat32(c.i0_a * 1000.0f, 0, 10000));
  deadzone_ = static_cast<int16_t>(round_sat32(c.deadzone_nm * 1e4f, 0, 32767));
  saturation_ = static_cast<int16_t>(round_sat32(c.saturation_nm * 1e4f, 0, 32767));
  if (saturation_ < deadzone_) saturation_ = deadzone_;
}

int16_t TorqueModel::shape(int16_t tau) const {
  const int16_t mag = tau < 0 ? (tau == -32768 ? 32767 : -tau) : tau;
  if (mag < deadzone_ || mag == 0) return 0;
  const int16_t out = mag > saturation_ ? saturation_ : mag;
  return tau < 0 ? static_cast<int16_t>(-out) : out;
}

int16_t TorqueModel::current_for_torque(int16_t tau) const {
  if (tau == 0) return 0;
  const int32_t mag = tau < 0 ? -static_cast<int32_t>(tau) : tau;
  if (mag > tau_lim_) return tau < 0 ? static_cast<int16_t>(-32767) : static_cast<int16_t>(32767);
  const int32_t i = i0_ma_ + ((mag * slope_q16_ + 0x8000L) >> 16);
  const int16_t s = sat16(i);
  return tau < 0 ? static_cast<int16_t>(-s) : s;
}

uint16_t adc_counts_for_current_ma(int16_t ma) {
  if (ma <= 0) return 0;
  const uint32_t c = (static_cast<uint32_t>(ma) * 64u + 312u) / 625u;
  return c > 1023u ? 1023u : static_cast<uint16_t>(c);
}

}  // namespace synhand
