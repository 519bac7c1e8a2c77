// test_filter.cpp — moving average and IIR: step response, steady state, exact means.
#include "doctest_include.h"

#include "core/control/filter.h"

using namespace synhand;

TEST_CASE("moving average: exact mean of the last N samples") {
  MovingAverageN<8> ma(8);
  int32_t q = 0;
  const int16_t xs[] = {10, 20, 30, 40, 50, 60, 70, 80, 90, 100};
  ma.reset(0);
  for (int16_t x : xs) q = ma.step(x);
  // last 8: 30..100, mean 65
  CHECK(ma.sum() == 520);
  CHECK(q == 65 * 256);
  CHECK(ma.value() == 65);
  // fractional mean resolved in Q8: 1,0,0,0,0,0,0,0 -> 0.125
  ma.reset(0);
  ma.step(1);
  CHECK(ma.value_q8() == 32);
}

TEST_CASE("moving average: primed by the first sample, step response is a ramp of N samples") {
  MovingAverageN<64> ma(16);
  ma.step(100);  // primes: no ramp from zero
  CHECK(ma.value() == 100);
  for (int i = 1; i <= 16; ++i) {
    ma.step(500);
    CHECK(ma.value_q8() == (100 * (16 - i) + 500 * i) * 256 / 16);
  }
  // settled exactly after N samples
  for (int i = 0; i < 50; ++i) ma.step(500);
  CHECK(ma.value_q8() == 500 * 256);
}

TEST_CASE("moving average: non power-of-two length (the thesis' 50)") {
  MovingAverageN<64> ma(50);
  int32_t exact = 0;
  // The first sample primes the ring; after 50 samples the window is exactly those 50.
  for (int i = 0; i < 50; ++i) {
    const int16_t x = static_cast<int16_t>(20 + (i % 7));
    ma.step(x);
    exact += x;
  }
  CHECK(ma.sum() == exact);
  const double mean_q8 = exact * 256.0 / 50.0;
  CHECK(ma.value_q8() == doctest::Approx(mean_q8).epsilon(0.001));
  // constant input: within the reciprocal's 0.1 % at full ADC scale
  ma.reset(1023);
  CHECK(ma.value_q8() == doctest::Approx(1023 * 256).epsilon(0.001));
  // length clamps to the capacity
  ma.configure(200);
  CHECK(ma.length() == 64);
  ma.configure(0);
  CHECK(ma.length() == 1);
  CHECK(ma.step(-7) == -7 * 256);
}

TEST_CASE("iir: steady state exact, step to 63 % in 2^shift samples") {
  LowPass lp;
  lp.configure(4);
  lp.step(0);
  int n63 = 0;
  for (int i = 1; i <= 200; ++i) {
    lp.step(1000);
    if (!n63 && lp.value_q8() >= static_cast<int32_t>(0.632 * 1000 * 256)) n63 = i;
  }
  // first-order: 1 - (15/16)^n >= 0.632 at n = 16
  CHECK(n63 == 16);
  CHECK(lp.value() == 1000);
  CHECK(lp.value_q8() >= 1000 * 256 - 8);
  CHECK(lp.value_q8() <= 1000 * 256 + 8);
  for (int i = 0; i < 300; ++i) lp.step(-250);
  CHECK(lp.value() == -250);
  // shift 0 passes the input through
  lp.configure(0);
  CHECK(lp.step(42) == 42 * 256);
}

TEST_CASE("iir: white-noise reduction matches alpha/(2-alpha)") {
  LowPass lp;
  lp.configure(4);
  uint32_t s = 12345;
  double acc = 0, acc2 = 0;
  const int n = 200000;
  lp.reset(500);
  for (int i = 0; i < n; ++i) {
    s = s * 1103515245u + 12345u;
    const int16_t noise = static_cast<int16_t>(static_cast<int32_t>((s >> 16) % 201) - 100);  // uniform ±100
    const double y = lp.step(static_cast<int16_t>(500 + noise)) / 256.0;
    if (i > 1000) {
      acc += y;
      acc2 += y * y;
    }
  }
  const double m = acc / (n - 1001);
  const double var = acc2 / (n - 1001) - m * m;
  const double var_in = (201.0 * 201.0 - 1.0) / 12.0;
  CHECK(m == doctest::Approx(500.0).epsilon(0.002));
  // alpha = 1/16: var ratio = (1/16)/(31/16) = 1/31 -> sigma / 5.57
  CHECK(var / var_in == doctest::Approx(1.0 / 31.0).epsilon(0.05));
}

TEST_CASE("current filter: kind and length from the config") {
  CHECK(iir_shift_for_length(1) == 0);
  CHECK(iir_shift_for_length(16) == 4);
  CHECK(iir_shift_for_length(22) == 4);
  CHECK(iir_shift_for_length(23) == 5);
  CHECK(iir_shift_for_length(50) == 6);
  CHECK(iir_shift_for_length(64) == 6);

  CurrentFilter f;
  f.configure(FILTER_MOVING_AVERAGE, 4);
  f.step(0);
  f.step(100);
  CHECK(f.value_q6() == 25 * 64);
  f.configure(FILTER_IIR, 16);
  f.step(0);
  f.step(160);
  CHECK(f.value_q6() == 10 * 64);
  CHECK(f.kind() == FILTER_IIR);
}

TEST_CASE("current filter: full-scale steps do not wrap, both kinds settle to within 2^(shift-1) of Q6") {
  for (uint8_t kind = 0; kind < 2; ++kind) {
    const uint8_t lens[] = {1, 16, 50, 64};
    for (uint8_t len : lens) {
      CurrentFilter f;
      f.configure(kind, len);
      f.step(0);
      uint32_t prev = 0;
      for (int i = 0; i < 2000; ++i) {
        const uint32_t y = f.step(1023);
        CHECK(y >= prev);  // monotonic: no wrap-around on the way up
        prev = y;
      }
      CHECK(f.value_q6() == doctest::Approx(1023 * 64).epsilon(0.002));
      // 2^(shift-1) of Q6, from below after a rise and from above after a fall: half a count at
      // shift 6 (the rise stops one Q6 unit nearer)
      const unsigned band = f.shift() ? 1u << (f.shift() - 1) : 0u;
      if (kind == FILTER_IIR) CHECK(1023u * 64u - f.value_q6() <= band);
      for (int i = 0; i < 2000; ++i) f.step(0);
      CHECK(f.value_q6() <= (kind == FILTER_IIR ? band : 0u));
      if (len == 1) continue;  // no averaging at length 1
      // the thesis' operating range: 20..30 counts (0.2-0.3 A), resolved below one count
      for (int i = 0; i < 2000; ++i) f.step(static_cast<uint16_t>(20 + (i & 1)));
      CHECK(f.value_q6() >= 20 * 64 + 16);
      CHECK(f.value_q6() <= 20 * 64 + 48);
    }
  }
}

TEST_CASE("current filter: the IIR's unsigned step is y += (x - y + 2^(s-1)) >> s, exactly, for any state and sample") {
  // The signed formula in 32 bits against the filter's two unsigned branches, every shift the
  // config can give, the whole 10-bit input range against states across the whole Q6 range.
  for (uint8_t len = 1; len <= CurrentFilter::kMaxLength; ++len) {
    CurrentFilter f;
    f.configure(FILTER_IIR, len);
    const uint8_t s = f.shift();
    uint32_t lcg = 12345u + len;
    f.step(0);
    int32_t y = 0;
    long mismatches = 0;
    for (int i = 0; i < 20000; ++i) {
      lcg = lcg * 1103515245u + 12345u;
      // long runs at the rails and random samples between: the state visits both extremes
      const uint16_t adc = (i / 500) % 3 == 0 ? 1023 : ((i / 500) % 3 == 1 ? 0 : static_cast<uint16_t>((lcg >> 8) % 1024));
      const int32_t d = static_cast<int32_t>(adc) * 64 - y;
      y += (d + (s ? (1L << (s - 1)) : 0)) >> s;
      if (f.step(adc) != static_cast<uint16_t>(y)) ++mismatches;
    }
    CHECK_MESSAGE(mismatches == 0, "length ", int(len), " shift ", int(s));
  }
}
