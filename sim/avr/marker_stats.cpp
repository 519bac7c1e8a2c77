// marker_stats.cpp — pairing GPIOR0 marker codes into spans and summarising them.
#include "marker_stats.h"

#include <algorithm>

namespace synhand {
namespace simavr {

namespace {

// Codes from firmware/avr/cycle_markers.h and the core's HalTrace (firmware/core/hal.h).
struct Pair {
  uint8_t begin, end;
  bool isr;
};
const Pair kPairs[MarkerStats::kSpans] = {
  {0x01, 0x02, false},  // Firmware::poll()
  {0x03, 0x04, false},  // control tick
  {0x05, 0x06, false},  // telemetry
  {0x10, 0x11, true},   // USART0 RX ISR
  {0x12, 0x13, true},   // USART0 UDRE ISR
  {0x20, 0x21, true},   // encoder pin-change ISR
  {0x30, 0x31, true},   // ADC ISR
  {0x00, 0x00, false},  // telemetry frame: derived (kFrameDone)
  {0x08, 0x09, false},  // a command's handler and reply (Link::poll)
  {0x0A, 0x0B, false},  // one DC joint's update (Joint::update, in the tick)
};
const uint8_t kWatchdog = 0x40;
const uint8_t kFrameDone = 0x07;  // HAL_TRACE_STREAM_FRAME_DONE

}  // namespace

void SpanStats::add(uint64_t incl, uint64_t excl) {
  ++count;
  total += incl;
  total_excl += excl;
  min = std::min(min, incl);
  max = std::max(max, incl);
  min_excl = std::min(min_excl, excl);
  max_excl = std::max(max_excl, excl);
}

void SpanStats::add_period(uint64_t p) {
  ++period_n;
  period_total += p;
  period_min = std::min(period_min, p);
  period_max = std::max(period_max, p);
}

const char* MarkerStats::span_name(int s) {
  static const char* const kNames[kSpans] = {"poll", "tick", "telemetry", "uart_rx", "uart_tx", "encoder", "adc",
                                             "telemetry_frame", "command", "joint"};
  return (s >= 0 && s < kSpans) ? kNames[s] : "?";
}

MarkerStats::MarkerStats() { reset(0); }

bool MarkerStats::in_isr() const {
  if (exact_isr_) return in_vector_;
  for (int s = 0; s < kSpans; ++s)
    if (kPairs[s].isr && open_[s].open) return true;
  return false;
}

int MarkerStats::span_by_name(const std::string& name) {
  for (int s = 0; s < kSpans; ++s)
    if (name == span_name(s)) return s;
  return -1;
}

void MarkerStats::reset(uint64_t now_cycle) {
  for (int s = 0; s < kSpans; ++s) {
    spans_[s] = SpanStats();
    open_[s].have_last = false;  // a span open now still ends normally
  }
  isr_cycles_ = 0;
  marks_ = watchdog_ = unknown_ = 0;
  since_ = now_cycle;
  idle_polls_ = SpanStats();
  frame_incl_ = frame_excl_ = frame_pieces_ = 0;
  // A span open now began before the statistics: it is not counted when it ends.
  for (int s = 0; s < kSpans; ++s) open_[s].open = false;
}

void MarkerStats::on_mcu_reset() {
  for (int s = 0; s < kSpans; ++s) {
    open_[s].open = false;
    open_[s].have_last = false;
  }
  in_vector_ = false;
}

void MarkerStats::interrupt(bool running, uint64_t cycle) {
  exact_isr_ = true;
  if (running && !in_vector_) {
    in_vector_ = true;
    vector_begin_ = cycle;
  } else if (!running && in_vector_) {
    in_vector_ = false;
    isr_cycles_ += cycle - vector_begin_;
  }
}

void MarkerStats::mark(uint8_t code, uint64_t cycle) {
  ++marks_;
  if (code == kWatchdog) {
    ++watchdog_;
    return;
  }
  if (code == kFrameDone) {
    if (frame_pieces_) spans_[TELEMETRY_FRAME].add(frame_incl_, frame_excl_);
    frame_incl_ = frame_excl_ = frame_pieces_ = 0;
    return;
  }
  for (int s = 0; s < kSpans; ++s) {
    if (s == TELEMETRY_FRAME) continue;
    Open& o = open_[s];
    if (code == kPairs[s].begin) {
      if (s == POLL) poll_busy_ = false;
      else if (s == TICK || s == TELEMETRY || s == COMMAND) poll_busy_ = true;
      if (o.have_last) spans_[s].add_period(cycle - o.last_begin);
      o.last_begin = cycle;
      o.have_last = true;
      o.open = true;
      o.begin = cycle;
      o.isr_at_begin = isr_cycles_;
      return;
    }
    if (code == kPairs[s].end) {
      if (!o.open) return;  // began before the statistics did (or before a reset)
      o.open = false;
      const uint64_t incl = cycle - o.begin;
      const uint64_t inner = kPairs[s].isr ? 0 : isr_cycles_ - o.isr_at_begin;
      spans_[s].add(incl, incl >= inner ? incl - inner : 0);
      if (s == TELEMETRY) {
        frame_incl_ += incl;
        frame_excl_ += incl >= inner ? incl - inner : 0;
        ++frame_pieces_;
      }
      if (s == POLL && !poll_busy_) idle_polls_.add(incl, incl >= inner ? incl - inner : 0);
      if (kPairs[s].isr && !exact_isr_) isr_cycles_ += incl;
      return;
    }
  }
  ++unknown_;
}

void MarkerStats::write_json(FILE* f, uint64_t now_cycle, double f_cpu) const {
  const double elapsed = static_cast<double>(now_cycle > since_ ? now_cycle - since_ : 1);
  fprintf(f, "\"elapsed_cycles\": %llu, \"marks\": %llu, \"watchdog_marks\": %llu, \"unknown_marks\": %llu, \"spans\": {",
          (unsigned long long)(now_cycle - since_), (unsigned long long)marks_, (unsigned long long)watchdog_,
          (unsigned long long)unknown_);
  for (int s = 0; s < kSpans; ++s) {
    const SpanStats& st = spans_[s];
    fprintf(f, "%s\"%s\": {\"count\": %llu", s ? ", " : "", span_name(s), (unsigned long long)st.count);
    if (st.count) {
      fprintf(f, ", \"mean\": %.2f, \"min\": %llu, \"max\": %llu, \"mean_excl\": %.2f, \"min_excl\": %llu, \"max_excl\": %llu, "
                 "\"total\": %llu, \"total_excl\": %llu, \"fraction\": %.6f, \"fraction_excl\": %.6f, \"per_s\": %.2f",
              double(st.total) / st.count, (unsigned long long)st.min, (unsigned long long)st.max,
              double(st.total_excl) / st.count, (unsigned long long)st.min_excl, (unsigned long long)st.max_excl,
              (unsigned long long)st.total, (unsigned long long)st.total_excl, st.total / elapsed, st.total_excl / elapsed,
              st.count / (elapsed / f_cpu));
    }
    if (st.period_n) {
      fprintf(f, ", \"period_mean\": %.2f, \"period_min\": %llu, \"period_max\": %llu", double(st.period_total) / st.period_n,
              (unsigned long long)st.period_min, (unsigned long long)st.period_max);
    }
    fprintf(f, "}");
  }
  // Load: ISR cycles plus what the poll passes did beyond an idle pass (the mean of passes that
  // ran neither a tick nor telemetry; none seen means every pass had work, the baseline is 0).
  const SpanStats& poll = spans_[POLL];
  const double idle = idle_polls_.count ? double(idle_polls_.total_excl) / idle_polls_.count : 0.0;
  double work = static_cast<double>(isr_cycles_);
  if (poll.count) work += static_cast<double>(poll.total_excl) - idle * poll.count;
  if (work < 0) work = 0;
  fprintf(f, "}, \"idle_poll\": {\"count\": %llu, \"mean_excl\": %.2f}, \"isr_cycles\": %llu, \"isr_fraction\": %.6f, "
             "\"load_fraction\": %.6f",
          (unsigned long long)idle_polls_.count, idle, (unsigned long long)isr_cycles_, isr_cycles_ / elapsed,
          work / elapsed);
}

uint64_t Samples::percentile(double p) const {
  if (v_.empty()) return 0;
  std::vector<uint64_t> s(v_);
  size_t k = static_cast<size_t>(p * (s.size() - 1) + 0.5);
  if (k >= s.size()) k = s.size() - 1;
  std::nth_element(s.begin(), s.begin() + k, s.end());
  return s[k];
}

uint64_t Samples::max() const {
  uint64_t m = 0;
  for (uint64_t x : v_) m = std::max(m, x);
  return m;
}

}  // namespace simavr
}  // namespace synhand
