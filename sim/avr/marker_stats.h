// marker_stats.h — exact cycle statistics from the firmware's GPIOR0 marker writes (avr/cycle_markers.h).
//
// Each BEGIN/END code pair is timed on its own, so nested spans (a control tick inside a poll
// pass, an ISR inside either) are all measured. ISRs never nest on these boards, so the cycles
// spent in ISRs during a span can be subtracted to give the span's own ("exclusive") cost. The
// cycles subtracted are the interrupts' whole cost, from the vector taken to its reti, when the
// harness reports them (interrupt()); the ISR spans' markers alone would miss the interrupt
// response and each ISR's prologue and epilogue (~20 cycles an interrupt).
#pragma once
#include <stdint.h>
#include <stdio.h>

#include <string>
#include <vector>

namespace synhand {
namespace simavr {

struct SpanStats {
  uint64_t count = 0;
  uint64_t total = 0, total_excl = 0;
  uint64_t min = UINT64_MAX, max = 0, max_excl = 0, min_excl = UINT64_MAX;
  // Begin-to-begin period (for the 1 kHz tick: its jitter).
  uint64_t period_n = 0, period_total = 0, period_min = UINT64_MAX, period_max = 0;
  void add(uint64_t incl, uint64_t excl);
  void add_period(uint64_t p);
};

class MarkerStats {
 public:
  // TELEMETRY times each piece of a telemetry frame (its snapshot, its fields, its body, each
  // piece of its check); TELEMETRY_FRAME, derived, the pieces of one frame added up, counted at
  // the frame's end mark (HAL_TRACE_STREAM_FRAME_DONE).
  // COMMAND: a valid host frame's handler and reply. JOINT: one DC joint's update in the tick.
  enum Span { POLL, TICK, TELEMETRY, UART_RX, UART_TX, ENCODER, ADC, TELEMETRY_FRAME, COMMAND, JOINT, kSpans };
  static const char* span_name(int s);
  static int span_by_name(const std::string& name);  // -1 when unknown

  MarkerStats();
  void reset(uint64_t now_cycle);
  // One write to GPIOR0 at a cycle.
  void mark(uint8_t code, uint64_t cycle);
  // A reset ends every open span unmeasured.
  void on_mcu_reset();
  // The core took an interrupt (running) or returned from one, at a cycle.
  void interrupt(bool running, uint64_t cycle);

  uint64_t isr_cycles() const { return isr_cycles_; }
  uint64_t marks() const { return marks_; }
  uint64_t watchdog_marks() const { return watchdog_; }
  uint64_t unknown_marks() const { return unknown_; }
  const SpanStats& span(int s) const { return spans_[s]; }
  uint64_t since_cycle() const { return since_; }
  // Whether a span is open now, and whether any ISR span is (for a profile of one span's own cycles).
  bool is_open(int s) const { return s >= 0 && s < kSpans && open_[s].open; }
  bool in_isr() const;

  // JSON object body (no braces), cycles and derived fractions over [since, now].
  void write_json(FILE* f, uint64_t now_cycle, double f_cpu) const;

 private:
  struct Open {
    bool open = false;
    uint64_t begin = 0;
    uint64_t isr_at_begin = 0;
    uint64_t last_begin = 0;
    bool have_last = false;
  };
  SpanStats spans_[kSpans];
  Open open_[kSpans];
  uint64_t isr_cycles_ = 0;
  bool exact_isr_ = false;  // interrupt() reports them: ISR cycles from vector to reti
  bool in_vector_ = false;
  uint64_t vector_begin_ = 0;
  uint64_t marks_ = 0, watchdog_ = 0, unknown_ = 0;
  // Poll passes that ran neither a tick nor telemetry: the cost of a pass with nothing to do.
  bool poll_busy_ = false;
  SpanStats idle_polls_;
  uint64_t frame_incl_ = 0, frame_excl_ = 0, frame_pieces_ = 0;  // the telemetry frame so far
  uint64_t since_ = 0;
};

// Round-trip samples (cycles) with percentiles on demand.
class Samples {
 public:
  void add(uint64_t v) {
    if (v_.size() < kMax) v_.push_back(v);
    ++n_;
  }
  void clear() { v_.clear(); n_ = 0; }
  uint64_t n() const { return n_; }
  // p in [0, 1]; 0 when empty.
  uint64_t percentile(double p) const;
  uint64_t max() const;

 private:
  static const size_t kMax = 200000;
  std::vector<uint64_t> v_;
  uint64_t n_ = 0;
};

}  // namespace simavr
}  // namespace synhand
