// filter.cpp — moving average bookkeeping and the selectable current filter.
#include "core/control/filter.h"

namespace synhand {

const uint8_t CurrentFilter::kMaxLength;

MovingAverage::MovingAverage(int16_t* ring, uint8_t capacity)
    : ring_(ring), sum_(0), recip_q15_(0), cap_(capacity ? capacity : 1), len_(1), pos_(0), log2_len_(0),
      primed_(false) {
  configure(cap_);
}

void MovingAverage::configure(uint8_t length) {
  if (length < 1) length = 1;
  if (length > cap_) length = cap_;
  len_ = length;
  log2_len_ = 0xFF;
  for (uint8_t k = 0; k < 8; ++k) {
    if ((1u << k) == len_) log2_len_ = k;
  }
  recip_q15_ = static_cast<int16_t>((32768L + len_ / 2) / len_ > 32767 ? 32767 : (32768L + len_ / 2) / len_);
  primed_ = false;
}

void MovingAverage::reset(int16_t x) {
  for (uint8_t i = 0; i < len_; ++i) ring_[i] = x;
  sum_ = static_cast<int32_t>(x) * len_;
  pos_ = 0;
  primed_ = true;
}

int32_t MovingAverage::step(int16_t x) {
  if (!primed_) {
    reset(x);
  } else {
    sum_ += static_cast<int32_t>(x) - ring_[pos_];
    ring_[pos_] = x;
    if (++pos_ >= len_) pos_ = 0;
  }
  return value_q8();
}

int32_t MovingAverage::value_q8() const {
  // ·256 rather than << 8: the sum may be negative, and a left shift of one is undefined.
  if (log2_len_ != 0xFF) return (sum_ * 256) >> log2_len_;  // |sum| <= 2^21, so ·256 fits
  if (len_ == 1) return sum_ * 256;
  return (sum_ * recip_q15_) >> 7;
}

uint8_t iir_shift_for_length(uint16_t length) {
  // Nearest power of two on a log scale: 2^k is nearest when length < 2^k·√2.
  uint8_t k = 0;
  while (k < 12 && static_cast<uint32_t>(length) * 1000ul >= (1ul << k) * 1414ul) ++k;
  return k;
}

CurrentFilter::CurrentFilter()
    : y_q6_(0), sum_(0), recip_q15_(2048), round_up_(8), round_dn_(7), len_(16), pos_(0), shift_(4), alpha_q8_(16), kind_(FILTER_IIR),
      primed_(false) {
  configure(FILTER_IIR, 16);
}

void CurrentFilter::configure(uint8_t kind, uint8_t length) {
  kind_ = kind == FILTER_MOVING_AVERAGE ? FILTER_MOVING_AVERAGE : FILTER_IIR;
  if (length < 1) length = 1;
  if (length > kMaxLength) length = kMaxLength;
  len_ = length;
  recip_q15_ = static_cast<uint16_t>((32768u + len_ / 2) / len_);
  shift_ = iir_shift_for_length(length);
  if (shift_ > 6) shift_ = 6;  // 64 samples, the longest
  round_up_ = shift_ ? static_cast<uint8_t>(1u << (shift_ - 1)) : 0;
  round_dn_ = shift_ ? static_cast<uint8_t>(round_up_ - 1) : 0;
  alpha_q8_ = shift_ ? static_cast<uint8_t>(256u >> shift_) : 0;
  primed_ = false;
}

uint16_t CurrentFilter::prime(uint16_t adc) {
  for (uint8_t i = 0; i < len_; ++i) ring_[i] = adc;
  sum_ = static_cast<uint16_t>(adc * len_);
  pos_ = 0;
  y_q6_ = static_cast<uint16_t>(adc * 64u);
  primed_ = true;
  return y_q6_;
}

}  // namespace synhand
