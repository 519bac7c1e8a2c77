// scheduler.h — fixed-rate control tick and the lower-rate tasks, driven by a µs clock passed in.
//
// Due times advance by exactly one period per tick (never "now + period"), so the rate does
// not drift with loop jitter, and every comparison is an unsigned difference, so the 71.6-min
// wrap of the 32-bit µs clock is invisible. Lower-rate tasks run every N control ticks with a
// phase, so telemetry, journal and heartbeat land on different ticks. When a pass comes more
// than one period late the missed ticks are skipped (counted), not run back to back; the
// tick that runs gets dt = the whole elapsed periods, keeping the time base exact.
#pragma once
#include <stdint.h>

namespace synhand {

struct SchedulerStats {
  uint32_t ticks;         // control ticks run
  uint32_t missed;        // periods skipped because a pass came more than a period late
  uint16_t late;          // ticks that started later than late_threshold_us after their due time
  uint16_t overruns;      // ticks whose work ended after the next tick was due
  uint16_t max_late_us;   // worst start delay
  uint16_t max_busy_us;   // longest tick (tick_done - start)
};

class Scheduler {
 public:
  static const uint8_t kMaxTasks = 6;

  Scheduler();
  void configure(uint16_t period_us, uint16_t late_threshold_us);
  // Adds a task run every `every` control ticks, on ticks where (tick % every) == phase % every.
  // Returns its index (bit in tasks_due()), or 0xFF when the table is full.
  uint8_t add_task(uint16_t every, uint16_t phase);
  // every = 0 disables the task (e.g. telemetry off).
  void set_task_every(uint8_t task, uint16_t every);

  void start(uint32_t now_us);
  // Call on every pass of the main loop; true when a control tick is due now. Then dt_us()
  // and tasks_due() describe it.
  bool poll(uint32_t now_us);
  uint16_t dt_us() const { return dt_us_; }
  bool task_due(uint8_t task) const { return (due_mask_ >> task) & 1u; }
  uint8_t tasks_due() const { return due_mask_; }
  // Call when the tick's work is done: measures it and counts an overrun.
  void tick_done(uint32_t now_us);

  // Milliseconds of control ticks since start(), wrapping at 2^32 (49.7 days) like any
  // unsigned clock should: what the journal and other ms-based modules take as "now". (now_us
  // / 1000 would wrap at 4.29e6 ms and break their unsigned differences every 71 minutes.)
  uint32_t now_ms() const { return ms_; }
  const SchedulerStats& stats() const { return stats_; }
  void clear_stats();
  uint32_t next_due_us() const { return next_due_; }
  // µs until the next tick is due (negative: due or late); the period before start().
  int32_t slack_us(uint32_t now_us) const {
    return started_ ? static_cast<int32_t>(next_due_ - now_us) : static_cast<int32_t>(period_us_);
  }
  uint16_t period_us() const { return period_us_; }

 private:
  struct Task {
    uint16_t every;
    uint16_t countdown;  // ticks until the next run
  };
  Task tasks_[kMaxTasks];
  SchedulerStats stats_;
  uint32_t next_due_;
  uint32_t tick_start_;
  uint32_t ms_;
  uint16_t ms_frac_us_;
  uint16_t period_us_;
  uint16_t late_threshold_us_;
  uint16_t dt_us_;
  uint8_t n_tasks_;
  uint8_t due_mask_;
  bool started_;
};

}  // namespace synhand
