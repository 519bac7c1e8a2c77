// joint_check.cpp — Joint::update() on the chip, where its usual tick is the assembly of
// firmware/avr/joint_update.S, against Joint::update_general() (core/control/joint.cpp), the C++
// update of every case: two joints given the same configuration, commands and inputs must return
// the same PWM and hold the same bytes after every tick. Random configurations (the defaults
// first; gains from 0 to saturating, both filter kinds, every derivative filter, reversed motors
// and encoders, narrow limits, low PWM limits, other periods), commands between the ticks
// (modes, targets, torques, declared positions, current caps, a new configuration), and inputs
// (encoder walks and jumps, currents up to beyond the ADC's range, late and early ticks, thermal
// caps). Counts the ticks that met the usual tick's conditions, so that the assembly is known to
// have run them, and fails if too few did. Prints "PASS <n>" or the first difference on USART0,
// then sleeps. Built and run by tests/avr/test_asm_on_chip_avr.py.
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "chip_check.h"
#include "core/control/joint.h"

namespace synhand {

// The joint's privates for this check only (Joint names JointLayout its friend for
// firmware/avr/joint_layout.cpp, which this program does not link).
struct JointLayout {
  // Before the tick: what joint_update.S tests on entry.
  static bool usual_before(const Joint& j, const JointInput& in) {
    if (in.dt_us != j.dt_nom_us_ || !j.primed_ || j.hold_pending_) return false;
    if (j.filter_.kind_ != FILTER_IIR || !j.filter_.primed_ || !j.filter_.alpha_q8_) return false;
    if (j.mode_ == JOINT_POSITION) return true;
    if (j.mode_ != JOINT_TORQUE || j.transfer_) return false;
    return (j.dir_ > 0 && j.shaped_tau_ > 0) || (j.dir_ < 0 && j.shaped_tau_ < 0);
  }
  // After it, on the joint the general update ran: its measurements.
  static bool usual_after(const Joint& j, const JointInput& in) {
    int16_t regulate = j.regulate_capped_ma_;
    if (in.current_cap_ma < static_cast<uint16_t>(regulate)) regulate = static_cast<int16_t>(in.current_cap_ma);
    return j.pos_ >= j.pos_min_ && j.pos_ <= j.pos_max_ && regulate > 0;
  }
  // ...with the foldback stepping: |I| above its level, or the ceiling below the PWM limit.
  static bool folding(const Joint& before, const Joint& after) {
    return after.i_abs_ma_ > after.regulate_capped_ma_ || before.cap_q16_ != static_cast<int32_t>(before.pwm_limit_) * 65536L ||
           after.cap_q16_ != before.cap_q16_;
  }
  static uint8_t mode(const Joint& j) { return j.mode_; }
};

}  // namespace synhand

namespace {

using synhand::Joint;
using synhand::JointConfig;
using synhand::JointInput;

chip_check::XorShift32 rnd(0x5EEDF00Du);

int32_t pick(int32_t lo, int32_t hi) { return lo + static_cast<int32_t>(rnd() % static_cast<uint32_t>(hi - lo + 1)); }
bool one_in(uint16_t n) { return rnd() % n == 0; }

JointConfig random_config(uint16_t k) {
  JointConfig c = synhand::joint_config_defaults();
  if (k == 0) return c;  // the boards' own first
  static const float kCountsPerRad[] = {149.0f, -149.0f, 4325.0f, 10.0f, 12000.0f, -30000.0f, 2.5f};
  c.counts_per_rad = kCountsPerRad[rnd() % 7];
  c.motor_reversed = rnd() & 1;
  c.pos_min_rad = static_cast<float>(one_in(4) ? pick(-32000, 2000) : pick(-32000, -20000)) * 1e-4f;
  c.pos_max_rad = static_cast<float>(one_in(4) ? pick(-2000, 32000) : pick(20000, 32000)) * 1e-4f;
  const float scale[] = {0.0f, 0.1f, 1.0f, 10.0f, 300.0f};
  c.pos_kp = static_cast<float>(pick(0, 40000)) * scale[rnd() % 5] * 0.1f;
  c.pos_ki = static_cast<float>(pick(0, 40000)) * scale[rnd() % 5];
  c.pos_kd = static_cast<float>(pick(0, 400)) * scale[rnd() % 5];
  c.cur_kp = static_cast<float>(pick(0, 1000)) * scale[rnd() % 5];
  c.cur_ki = static_cast<float>(pick(0, 30000)) * scale[rnd() % 5];
  c.current_limit_a = static_cast<float>(one_in(4) ? pick(0, 4000) : pick(1500, 4000)) * 1e-3f;
  c.current_regulate_a = one_in(2) ? 0.0f : static_cast<float>(pick(0, 4000)) * 1e-3f;
  c.foldback_gain = static_cast<float>(pick(0, 30000));
  c.soft_stop_gain = static_cast<float>(pick(0, 40000));
  c.pos_deadband_counts = static_cast<float>(pick(0, 300)) * 0.01f;
  c.pwm_limit = static_cast<int16_t>(one_in(3) ? pick(0, 1000) : 1000);
  c.current_filter = static_cast<uint8_t>(one_in(4) ? synhand::FILTER_MOVING_AVERAGE : synhand::FILTER_IIR);
  c.current_filter_len = static_cast<uint8_t>(pick(1, 64));
  c.pos_d_shift = static_cast<uint8_t>(pick(0, 8));
  c.dt_nominal_us = static_cast<uint16_t>(one_in(4) ? pick(200, 5000) : 1000);
  if (one_in(3)) {
    c.torque.deadzone_nm = static_cast<float>(pick(0, 300)) * 1e-4f;
    c.torque.saturation_nm = static_cast<float>(pick(0, 3000)) * 1e-4f;
  }
  return c;
}

uint32_t usual_pos = 0, usual_torque = 0, usual_folding = 0, ticks = 0;
Joint b_before;  // b before the tick

bool run() {
  for (uint16_t k = 0; k < 160; ++k) {
    Joint a, b;  // a: update(), b: update_general()
    JointConfig c = random_config(k);
    a.configure(c);
    b.configure(c);
    JointInput in;
    in.encoder_count = pick(-5000, 5000);
    in.current_adc = static_cast<uint16_t>(pick(0, 100));
    in.dt_us = c.dt_nominal_us;
    in.current_cap_ma = synhand::kNoCurrentCap;
    for (uint16_t step = 0; step < 700; ++step) {
      // ---- a command now and then, the same to both ----
      const uint32_t r = rnd() % 64;
      if (r == 0 || step == 1) {
        static const uint8_t kModes[] = {synhand::JOINT_POSITION, synhand::JOINT_POSITION, synhand::JOINT_TORQUE, synhand::JOINT_TORQUE,
                                         synhand::JOINT_POSITION, synhand::JOINT_OFF, 3 /* not a mode: off */};
        const uint8_t m = step == 1 ? static_cast<uint8_t>(synhand::JOINT_POSITION) : kModes[rnd() % 7];
        a.set_mode(m);
        b.set_mode(m);
      } else if (r < 4) {
        const int16_t t = static_cast<int16_t>(one_in(4) ? pick(-32768, 32767) : a.position() + pick(-800, 800));
        a.set_position_target(t);
        b.set_position_target(t);
      } else if (r < 7) {
        const int16_t t = static_cast<int16_t>(one_in(6) ? pick(-32768, 32767) : pick(-400, 400));
        a.set_torque_target(t);
        b.set_torque_target(t);
      } else if (r == 7 && one_in(4)) {
        const int16_t p = static_cast<int16_t>(pick(-20000, 20000));
        a.set_position(p, in.encoder_count);
        b.set_position(p, in.encoder_count);
      } else if (r == 8) {
        const uint16_t cap = one_in(2) ? synhand::kNoCurrentCap : static_cast<uint16_t>(pick(0, 2500));
        a.set_current_cap(cap);
        b.set_current_cap(cap);
      } else if (r == 9 && one_in(8)) {
        c = random_config(static_cast<uint16_t>(k + 1));
        a.configure(c);
        b.configure(c);
      }
      // ---- the tick's inputs ----
      if (one_in(500)) in.encoder_count += pick(-200000, 200000);
      else if (one_in(500)) in.encoder_count = pick(-2000, 2000);
      else in.encoder_count += pick(-4, 4);
      // mostly below the regulated level (1.4 A is 143 counts), now and then a spike or beyond 1023
      int32_t adc = static_cast<int32_t>(in.current_adc) + pick(-8, 8);
      if (adc > 140 && !one_in(20)) adc = pick(0, 100);
      if (one_in(200)) adc = pick(0, 1200);
      in.current_adc = static_cast<uint16_t>(adc < 0 ? 0 : adc);
      in.dt_us = one_in(30) ? static_cast<uint16_t>(pick(0, 6000)) : c.dt_nominal_us;
      if (one_in(300)) in.current_cap_ma = one_in(2) ? synhand::kNoCurrentCap : static_cast<uint16_t>(pick(0, 3000));

      const bool before = synhand::JointLayout::usual_before(b, in);
      memcpy(&b_before, &b, sizeof(Joint));
      const int16_t pa = a.update(in);
      const int16_t pb = b.update_general(in);
      ++ticks;
      if (before && synhand::JointLayout::usual_after(b, in)) {
        if (synhand::JointLayout::mode(b) == synhand::JOINT_POSITION) ++usual_pos;
        else ++usual_torque;
        if (synhand::JointLayout::folding(b_before, b)) ++usual_folding;
      }
      if (pa != pb || memcmp(&a, &b, sizeof(Joint)) != 0) {
        unsigned at = 0;
        const uint8_t* x = reinterpret_cast<const uint8_t*>(&a);
        const uint8_t* y = reinterpret_cast<const uint8_t*>(&b);
        while (at < sizeof(Joint) && x[at] == y[at]) ++at;
        fprintf(chip_check::out(), "FAIL case %u step %u mode %u: pwm %d want %d, first different byte %u (%u want %u)\n", k, step,
                synhand::JointLayout::mode(b), pa, pb, at, at < sizeof(Joint) ? x[at] : 0, at < sizeof(Joint) ? y[at] : 0);
        return false;
      }
    }
  }
  // The derivative's change at and around its clamp (±2047 LSB a tick), exactly: one count is one
  // LSB at 10000 counts/rad.
  {
    Joint a, b;
    JointConfig c = synhand::joint_config_defaults();
    c.counts_per_rad = 10000.0f;
    a.configure(c);
    b.configure(c);
    a.set_mode(synhand::JOINT_POSITION);
    b.set_mode(synhand::JOINT_POSITION);
    static const int16_t kSteps[] = {-2048, 2048, -2047, 2047, -2049, 2049, -1793, -1792, 1791, 1792, -2048, -2048, 4000, -4000, 0, 1};
    JointInput in;
    in.encoder_count = 0;
    in.current_adc = 20;
    in.dt_us = c.dt_nominal_us;
    in.current_cap_ma = synhand::kNoCurrentCap;
    for (uint16_t i = 0; i < 3 * sizeof(kSteps) / sizeof(kSteps[0]); ++i) {
      in.encoder_count += kSteps[i % (sizeof(kSteps) / sizeof(kSteps[0]))];
      const int16_t pa = a.update(in);
      const int16_t pb = b.update_general(in);
      ++ticks;
      if (pa != pb || memcmp(&a, &b, sizeof(Joint)) != 0) {
        fprintf(chip_check::out(), "FAIL derivative clamp step %u: pwm %d want %d\n", i, pa, pb);
        return false;
      }
    }
  }
  fprintf(chip_check::out(), "ticks %lu, usual in position mode %lu, in torque mode %lu, with the foldback stepping %lu\n",
          static_cast<unsigned long>(ticks), static_cast<unsigned long>(usual_pos), static_cast<unsigned long>(usual_torque),
          static_cast<unsigned long>(usual_folding));
  if (usual_pos < 18000 || usual_torque < 8000 || usual_folding < 9000) {
    fprintf(chip_check::out(), "FAIL too few usual ticks\n");
    return false;
  }
  return true;
}

}  // namespace

int main() {
  const bool passed = run();
  chip_check::finish(passed, usual_pos + usual_torque);
}
