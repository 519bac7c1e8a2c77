// thermal.cpp — the I²t model in fixed point; the model and the defaults are in thermal.h.
#include "core/safety/thermal.h"

#include "core/control/fixed_point.h"
#include "core/generated/protocol.h"

namespace synhand {

const uint16_t ThermalModel::kNoCap;

namespace {
const uint16_t kRMaxQ8 = 2380;  // 9.3·I_cont: (r² − 1)·256 stays below 2^15, ·dt below 2^31
}

ThermalConfig thermal_config_defaults() {
  ThermalConfig c;
  c.i_cont_a = proto::kDefaultThermalICont;  // protocol/synhand.toml
  c.tau_s = proto::kDefaultThermalTau;
  c.warn_fraction = 0.5f;
  c.peak_a = 1.4f;
  return c;
}

ThermalModel::ThermalModel()
    : heat_(0), trip_(234375L), warn_(117188L), ceiling_(292969L), slope_q15_(0), inv_icont_q24_(26630), frac_(0), cap_ma_(kNoCap),
      peak_ma_(1400), span_shift_(10), pct_bytes_(0), pct_recip_q16_(0), pct_(0), pct_stale_(true), tripped_(false) {
  configure(thermal_config_defaults());
}

void ThermalModel::configure(const ThermalConfig& c) {
  frac_ = 0;
  const int32_t icont = round_sat32(c.i_cont_a * 1000.0f, 50, 10000);
  inv_icont_q24_ = static_cast<uint32_t>((16777216L + icont / 2) / icont);
  const float fill = trip_ > 0 ? static_cast<float>(heat_) / static_cast<float>(trip_) : 0.0f;
  trip_ = round_sat32((c.tau_s < 0.001f ? 0.001f : c.tau_s) * 3906.25f, 1, 1L << 30);  // τ / 256 µs
  float wf = c.warn_fraction;
  if (wf < 0.0f) wf = 0.0f;
  if (wf > 0.99f) wf = 0.99f;
  warn_ = round_sat32(static_cast<float>(trip_) * wf, 0, trip_ - 1);
  ceiling_ = trip_ + (trip_ >> 2);  // bounded past the trip: the cooling time stays sane
  heat_ = round_sat32(fill * static_cast<float>(trip_), 0, trip_);  // keeps the fill across a reconfigure

  peak_ma_ = static_cast<int16_t>(round_sat32(c.peak_a * 1000.0f, 0, 32767));
  const int32_t end_ma = (icont * 7) / 8;
  const int32_t drop = peak_ma_ > end_ma ? peak_ma_ - end_ma : 0;
  const int32_t span = trip_ - warn_;
  span_shift_ = 0;
  while ((span >> span_shift_) > 32767) ++span_shift_;
  const int32_t span_s = (span >> span_shift_) > 0 ? (span >> span_shift_) : 1;
  slope_q15_ = (drop << 15) / span_s;  // drop <= 32767 -> fits
  // heat_percent() as a 16x32 multiply: E taken by whole bytes (a shift by a variable count
  // is a bit-at-a-time loop on the AVR) down to where 1.25 E_trip still fits 16 bits, and
  // 100 / that in Q16, once here rather than a division per telemetry frame.
  pct_bytes_ = 0;
  while (pct_bytes_ < 2 && (trip_ >> (8 * pct_bytes_)) > 52428L) ++pct_bytes_;  // E_trip < 2^31
  const int32_t t = trip_ >> (8 * pct_bytes_);
  pct_recip_q16_ = static_cast<uint32_t>(6553600.0f / static_cast<float>(t > 0 ? t : 1) + 0.5f);
  pct_stale_ = true;
  update_cap();
}

void ThermalModel::update(int16_t current_abs_ma, uint16_t dt_us) {
  uint16_t i = static_cast<uint16_t>(current_abs_ma < 0 ? -current_abs_ma : current_abs_ma);
  if (i > 12000) i = 12000;  // the ADC ends at 9990 mA; keeps i·inv within 32 bits for I_cont >= 50 mA
  // Taken as a 16-bit value (the high half of the product) so r² is a 16x16 multiply.
  uint16_t r = static_cast<uint16_t>((static_cast<uint32_t>(mulu16x32(i, static_cast<int32_t>(inv_icont_q24_))) + 0x8000ul) >> 16);
  if (r > kRMaxQ8) r = kRMaxQ8;
  // (r² − 1)·256, rounded; −256..21870
  const int16_t d_q8 = static_cast<int16_t>((static_cast<int32_t>(static_cast<uint32_t>(r) * r) - 65536L + 128) >> 8);
  // ·dt: I_cont²·µs·256. Its low 16 bits carry into frac_, the rest is heat in I_cont²·256 µs:
  // exact accumulation with byte-aligned shifts only.
  const int32_t a = mul16x32(d_q8, dt_us);  // |d_q8|·65535 < 2^31
  const uint32_t f = static_cast<uint32_t>(frac_) + static_cast<uint16_t>(a);
  frac_ = static_cast<uint16_t>(f);
  int32_t h = heat_ + (a >> 16) + static_cast<int32_t>(f >> 16);
  if (h < 0) {
    h = 0;
    frac_ = 0;
  }
  if (h > ceiling_) h = ceiling_;
  heat_ = h;
  pct_stale_ = true;
  if (heat_ >= trip_) tripped_ = true;
  else if (heat_ < warn_) tripped_ = false;
  if (tripped_ || heat_ >= warn_ || cap_ma_ != kNoCap) update_cap();
}

void ThermalModel::update_cap() {
  if (tripped_) {
    cap_ma_ = 0;
  } else if (heat_ < warn_) {
    cap_ma_ = kNoCap;
  } else {
    const int32_t x = (heat_ - warn_) >> span_shift_;  // <= 32767
    const int32_t c = peak_ma_ - ((x * slope_q15_) >> 15);
    cap_ma_ = static_cast<uint16_t>(c < 0 ? 0 : c);
  }
}

uint8_t ThermalModel::heat_percent() const {
  if (!pct_stale_) return pct_;
  pct_stale_ = false;
  if (heat_ <= 0) return pct_ = 0;  // heat_ <= ceiling_ = 1.25 E_trip
  // E >> 8·pct_bytes_ (<= 2): on the AVR two of its bytes read in place, where a 32-bit shift
  // picked by a switch and a library multiply cost about 90 cycles a joint.
#if defined(__AVR__)
  const uint8_t* b = reinterpret_cast<const uint8_t*>(&heat_) + pct_bytes_;
  const uint16_t h = static_cast<uint16_t>(b[0] | (static_cast<uint16_t>(b[1]) << 8));
#else
  const uint16_t h = static_cast<uint16_t>(static_cast<uint32_t>(heat_) >> (8 * pct_bytes_));
#endif
  const uint32_t p = (static_cast<uint32_t>(mulu16x32(h, static_cast<int32_t>(pct_recip_q16_))) + 0x8000ul) >> 16;
  return pct_ = p > 255 ? 255 : static_cast<uint8_t>(p);  // <= 125
}

uint32_t ThermalModel::cooldown_remaining_ms() const {
  // At I = 0 the heat falls by 1 unit (I_cont²·256 µs) every 256 µs: 3.90625 units per ms.
  if (heat_ <= 0) return 0;
  return static_cast<uint32_t>((static_cast<uint32_t>(heat_) * 64u + 249u) / 250u);
}

}  // namespace synhand
