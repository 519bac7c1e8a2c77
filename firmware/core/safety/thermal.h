// thermal.h — I²t thermal model of one DC motor: derate, trip, cool, and the time to cool.
//
// heat E accumulates (I² − I_cont²)·dt and never goes below 0: above the continuous current
// the motor heats, below it it cools (at I = 0 at the rate I_cont²). It trips at
// E_trip = I_cont²·τ, i.e. after τ at √2·I_cont. Defaults for the 6 V 78:1 gearmotor:
// I_cont = 0.63 A (its nominal current, thesis 3.3.3), τ = 60 s, so from cold the stall
// current (~2.8 A) trips after 3.2 s, 1.6 A after 11 s, 1.0 A after 39 s; the torque mode's
// eq 5.6 saturation (0.30 A) never heats it.
// Past the warning level (default half of E_trip) the current cap falls linearly from peak
// (the joint's regulated current, 1.4 A) to 7/8·I_cont at the trip level: a joint that obeys
// the cap settles just under the trip (at ~95 % of it with the defaults); the trip is the
// backstop for one that does not. Tripped holds the cap at 0 until E is back below warning.
//
// Fixed point, normalised to I_cont so the tick needs no variable shift: r = I/I_cont in Q8
// (rounded; I above 9.3·I_cont, 5.8 A with the defaults, heats as 9.3·I_cont),
// (r² − 1)·256 times dt in µs, accumulated exactly as int32 heat in units of I_cont²·256 µs
// plus a 16-bit fraction. E_trip = τ/256 µs (234375 for 60 s).
#pragma once
#include <stdint.h>

namespace synhand {

struct ThermalConfig {
  float i_cont_a;       // protocol thermal_i_cont (0.63 A)
  float tau_s;          // protocol thermal_tau (60 s)
  float warn_fraction;  // 0.5: derating starts at this fraction of E_trip
  float peak_a;         // 1.4: cap at the warning level (the joint's regulated current)
};

ThermalConfig thermal_config_defaults();

class ThermalModel {
 public:
  static const uint16_t kNoCap = 0xFFFF;

  ThermalModel();
  void configure(const ThermalConfig& c);
  void reset() {
    heat_ = 0;
    pct_stale_ = true;
    frac_ = 0;
    tripped_ = false;
    update_cap();
  }

  // Once per control tick with the filtered |I|.
  void update(int16_t current_abs_ma, uint16_t dt_us);

  uint16_t current_cap_ma() const { return cap_ma_; }  // kNoCap below the warning level
  bool warning() const { return heat_ >= warn_; }
  bool tripped() const { return tripped_; }
  uint8_t heat_percent() const;  // E / E_trip, 0..255 (telemetry "thermal")
  // Time at zero current until E is 0 (the full overload budget is back): what the host
  // waits between trials instead of a fixed two minutes.
  uint32_t cooldown_remaining_ms() const;
  int32_t heat() const { return heat_; }
  int32_t trip_level() const { return trip_; }

 private:
  void update_cap();

  int32_t heat_;
  int32_t trip_;
  int32_t warn_;
  int32_t ceiling_;
  int32_t slope_q15_;    // cap drop, mA·2^-15 per (E − warn) >> span_shift_
  uint32_t inv_icont_q24_;  // 2^24 / I_cont[mA]: r_q8 = I·inv >> 16 (26630 for 630 mA)
  uint16_t frac_;       // heat below one unit, 2^-16
  uint16_t cap_ma_;
  int16_t peak_ma_;
  uint8_t span_shift_;
  uint8_t pct_bytes_;       // heat_percent(): E >> 8·pct_bytes_ fits 16 bits up to the ceiling
  uint32_t pct_recip_q16_;  // 100 / (E_trip >> 8·pct_bytes_), Q16
  // The last heat_percent(), good until the heat is written again. The heat moves at its model's
  // rate (every 2 n_dc ticks, docs/firmware_control.md), telemetry asks up to once a tick.
  mutable uint8_t pct_;
  mutable bool pct_stale_;
  bool tripped_;
};

}  // namespace synhand
