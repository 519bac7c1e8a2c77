// filter.h — low-pass filters: moving average and first-order IIR, generic and as the
// joint's current-sense filter.
//
// LowPass and MovingAverage take int16 samples and give their output in Q8 of the input LSB
// (int32), so a signal that moves by less than one LSB is still resolved after filtering.
// CurrentFilter is the same pair specialised for 10-bit ADC samples on the 1 kHz path. All
// are primed by the first sample after reset, so the output never ramps up from zero.
// Numbers behind the default (docs/firmware_control.md, "Current filter"): at 1 kHz the IIR
// with alpha = 1/16 delays by 15 ms, passes 10.3 Hz (-3 dB) and divides white noise by 5.6;
// the thesis' 50-sample average at 100 Hz delayed by 245 ms for a noise factor of 7.1.
#pragma once
#include <stdint.h>

#include "core/control/fixed_point.h"

namespace synhand {

// Values of the protocol's FilterKind.
enum FilterKindId : uint8_t { FILTER_MOVING_AVERAGE = 0, FILTER_IIR = 1 };

// y += (x - y) · 2^-shift, state in Q8, the shift rounded: value() settles exactly on a
// constant input (shift <= 8); a step reaches 63 % after about 2^shift samples.
class LowPass {
 public:
  LowPass() : y_q8_(0), shift_(4), primed_(false) {}
  void configure(uint8_t shift) { shift_ = shift > 12 ? 12 : shift; }
  void reset() { primed_ = false; }
  void reset(int16_t x) { y_q8_ = static_cast<int32_t>(x) * 256; primed_ = true; }
  int32_t step(int16_t x) {
    const int32_t xq = static_cast<int32_t>(x) * 256;  // not << 8: x may be negative
    if (!primed_) {
      y_q8_ = xq;
      primed_ = true;
    } else if (shift_) {
      // Rounded so that rising and falling inputs settle equally close (within 2^(shift-1)
      // of Q8), not biased low as a plain arithmetic shift would be.
      y_q8_ += (xq - y_q8_ + (1L << (shift_ - 1))) >> shift_;
    } else {
      y_q8_ = xq;
    }
    return y_q8_;
  }
  int32_t value_q8() const { return y_q8_; }
  int16_t value() const { return static_cast<int16_t>((y_q8_ + 128) >> 8); }
  uint8_t shift() const { return shift_; }

 private:
  int32_t y_q8_;
  uint8_t shift_;
  bool primed_;
};

// Mean of the last `length` samples, O(1) per sample with a running sum over a ring the
// owner provides (2 bytes per sample). For power-of-two lengths the Q8 mean is exact; for
// others it uses a Q15 reciprocal (relative error <= length/65536, 0.1 % at 64) instead of a
// 32-bit division, which would cost ~600 cycles per sample on the AVR.
class MovingAverage {
 public:
  MovingAverage(int16_t* ring, uint8_t capacity);
  // 1..capacity; clears the history.
  void configure(uint8_t length);
  void reset() { primed_ = false; }
  void reset(int16_t x);
  int32_t step(int16_t x);
  int32_t sum() const { return sum_; }
  uint8_t length() const { return len_; }
  int32_t value_q8() const;
  int16_t value() const { return static_cast<int16_t>((value_q8() + 128) >> 8); }

 private:
  MovingAverage(const MovingAverage&) = delete;
  MovingAverage& operator=(const MovingAverage&) = delete;

  int16_t* ring_;
  int32_t sum_;
  int16_t recip_q15_;
  uint8_t cap_;
  uint8_t len_;
  uint8_t pos_;
  uint8_t log2_len_;  // 0xFF when length is not a power of two
  bool primed_;
};

// Moving average with its own ring.
template <uint8_t Capacity>
class MovingAverageN : public MovingAverage {
 public:
  explicit MovingAverageN(uint8_t length = Capacity) : MovingAverage(ring_, Capacity) { configure(length); }

 private:
  int16_t ring_[Capacity];
};

// The joint's current-sense filter: either kind, chosen by config (protocol current_filter,
// current_filter_len). The IIR's alpha is 1/length rounded to the nearest power of two.
// Specialised for 10-bit ADC samples on the 1 kHz path, all in 16 bits:
// - output and IIR state in Q6 counts (1023·64 < 2^16): the conversion to mA is the high half
//   of one 16x16 product;
// - the IIR's difference taken unsigned on either side of the state, so it never needs a 17th
//   bit, rounded to nearest exactly as y += (x - y + 2^(s-1)) >> s. With 6 fraction bits it
//   settles within 2^(s-1) of Q6 of a constant input, from below when the input rose and from
//   above when it fell: 1/8 count (1.2 mA) at the default alpha 1/16, half a count at the
//   longest (1/64), within the ADC's half LSB either way. (A 24-bit Q14 state settles exactly
//   and costs the joint update ~25 cycles more.)
// - the moving-average sum in 16 bits (64·1023).
// The moving-average ring costs 2 bytes per sample per joint whichever kind is selected
// (no dynamic allocation): 512 bytes for 4 joints at 64. A board that never uses the moving
// average can build with a smaller maximum.
#ifndef SYNHAND_CURRENT_FILTER_MAX_LEN
#define SYNHAND_CURRENT_FILTER_MAX_LEN 64
#endif

class CurrentFilter {
 public:
  static const uint8_t kMaxLength = SYNHAND_CURRENT_FILTER_MAX_LEN;
  CurrentFilter();
  void configure(uint8_t kind, uint8_t length);
  void reset() { primed_ = false; }
  SYNHAND_ALWAYS_INLINE uint16_t step(uint16_t adc);  // 0..1023 in, Q6 counts out
  uint16_t value_q6() const { return y_q6_; }
  // The IIR, primed and filtering (alpha < 1): step() is its usual step.
  bool iir_ready() const { return primed_ && kind_ == FILTER_IIR && alpha_q8_ != 0; }
  uint8_t kind() const { return kind_; }
  uint8_t length() const { return len_; }
  uint8_t shift() const { return shift_; }

 private:
  CurrentFilter(const CurrentFilter&) = delete;
  CurrentFilter& operator=(const CurrentFilter&) = delete;
  uint16_t prime(uint16_t adc);

  friend struct JointLayout;  // firmware/avr/joint_layout.cpp: the fields joint_update.S reads
  uint16_t y_q6_;       // output (the IIR's state)
  uint16_t sum_;        // moving average: sum of the ring
  uint16_t recip_q15_;  // 32768 / length
  uint8_t round_up_;    // IIR: 2^(s-1), added to a rising difference
  uint8_t round_dn_;    // IIR: 2^(s-1) - 1, added to a falling one (the floor on the negative side)
  uint8_t len_;
  uint8_t pos_;
  uint8_t shift_;       // IIR, 0..6
  uint8_t alpha_q8_;    // IIR: 2^(8 - shift), 0 for shift 0
  uint8_t kind_;
  bool primed_;
  uint16_t ring_[kMaxLength];  // last, so the fields above stay within short reach
};
static_assert(SYNHAND_CURRENT_FILTER_MAX_LEN >= 1 && SYNHAND_CURRENT_FILTER_MAX_LEN <= 64,
              "the current filter's sum and state are 16 bits: 64 samples of 1023 at most");

SYNHAND_ALWAYS_INLINE uint16_t CurrentFilter::step(uint16_t adc) {
  if (adc > 1023) adc = 1023;
  if (!primed_) return prime(adc);
  uint16_t y = y_q6_;
  if (kind_ == FILTER_IIR) {
    const uint16_t x = mulu16x8_lo16(adc, 64);
    // 65472 + 32 at most on either side: no wrap. The shift as a product by 2^(8-s) (a shift
    // by a configured count is a loop on the AVR); s = 0 follows the input.
    if (!alpha_q8_) y = x;
    else if (x >= y) y = static_cast<uint16_t>(y + mulu16x8_hi16(static_cast<uint16_t>(x - y + round_up_), alpha_q8_));
    else y = static_cast<uint16_t>(y - mulu16x8_hi16(static_cast<uint16_t>(y - x + round_dn_), alpha_q8_));
  } else {
    sum_ = static_cast<uint16_t>(sum_ + adc - ring_[pos_]);
    ring_[pos_] = adc;
    if (++pos_ >= len_) pos_ = 0;
    // mean·64 = sum·(32768/len) / 512; exact for power-of-two lengths
    y = static_cast<uint16_t>((mulu16x16(sum_, recip_q15_) + 256u) >> 9);
  }
  y_q6_ = y;
  return y;
}

// shift for an IIR that averages about `length` samples: round(log2(length)), 0..12.
uint8_t iir_shift_for_length(uint16_t length);

}  // namespace synhand
