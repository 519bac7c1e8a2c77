// firmware.cpp — the board application: handlers, scheduling, telemetry, safety, storage.
#include "core/app/firmware.h"

#include <string.h>

#include "core/storage/eeprom_layout.h"

namespace synhand {

namespace {

inline int16_t clamp16(int32_t v, int16_t lo, int16_t hi) {
  return v < lo ? lo : (v > hi ? hi : static_cast<int16_t>(v));
}

// Signed difference of two wrapping µs timestamps (valid within ±35 minutes).
inline int32_t us_diff(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b); }

const uint16_t kTickUs = 1000000u / proto::kControlRateHz;
// The gearmotor's stall torque in the protocol's torque unit (1e-4 N·m).
constexpr int16_t kStallTorqueLsb = static_cast<int16_t>(proto::kStallTorqueNm / proto::kTorqueLsbNm + 0.5f);
const uint16_t kHeartbeatTicks = proto::kHeartbeatPeriodMs * 1000u / kTickUs;
const uint16_t kServoTargetsTicks = proto::kServoTargetsPeriodMs * 1000u / kTickUs;
const uint16_t kJournalTicks = 100;  // the journal decides at 10 Hz whether to record
const uint32_t kJointFaults = 0x00FFFF00ul;  // bits 8..23: encoder, over-current, thermal, driver
const uint8_t kOvercurrentUpdates = 100;     // 100 ms above current_limit at the 1 kHz joint rate
// Between the ticks (Firmware::background): a piece of work begins only with time left before
// the next tick for what it costs on the board, the interrupts that come meanwhile included
// (tools/bench board): a telemetry frame (its heat, COBS body and check in one pass) about
// 2.7 k cycles, under 220 µs; an accel_bulk frame (109 bytes of samples) up to 5 k, under
// 360 µs. A command (its frame checked, its handler, its reply) takes up to about 3.7 k
// (under 300 µs), as does a journal record begun; a command that does not fit waits, two
// periods at most.
const int32_t kTelemetryFrameSlackUs = 220;
const int32_t kAccelFrameSlackUs = 360;
const int32_t kCommandSlackUs = 300;

// Fault bits of joint j (encoder, over-current, thermal, driver = bits 0..3 of its nibble), as a
// table: 1ul << (8 + 4 j) is a bit-at-a-time loop on the AVR, ~100 cycles each time.
const uint32_t kJointFaultNibble[proto::kMaxDcJoints] = {1ul << 8, 1ul << 12, 1ul << 16, 1ul << 20};
static_assert(proto::kFaultBitEncoderJ0 == 8 && proto::kFaultBitOvercurrentJ0 == 9 &&
                  proto::kFaultBitThermalJ0 == 10 && proto::kFaultBitDriverJ0 == 11,
              "the per-joint fault nibble of protocol/synhand.toml");

// The NACK detail of a joint mask naming joints the board does not have: the first such joint.
uint8_t first_joint_from(uint8_t mask, uint8_t n) {
  uint8_t j = n;
  while (!(mask >> j & 1u)) ++j;
  return j;
}

const uint8_t kDetailNotAJoint = 255;  // set_mode: the mode field, not a joint, is wrong

uint16_t ticks_for_rate(float hz) {
  if (!(hz > 0)) return 0;
  const float t = proto::kControlRateHz / hz + 0.5f;
  return t < 1 ? 1 : static_cast<uint16_t>(t);
}

}  // namespace

Firmware::Firmware(Hal& hal, const BoardInfo& info)
    : hal_(hal),
      info_(info),
      link_(hal),
      eeprom_(hal),
      store_(eeprom_, kEepromConfigSlotA, kEepromConfigSlotB, kEepromConfigSlotSize),
      journal_(eeprom_, kEepromJournalBase, kEepromJournalSize) {
  memset(enabled_ticks_, 0, sizeof enabled_ticks_);
  memset(overcurrent_ticks_, 0, sizeof overcurrent_ticks_);
  memset(servo_target_, 0, sizeof servo_target_);
  memset(counts_per_rad_, 0, sizeof counts_per_rad_);
  known_mask_ = 0;
  round_robin_ = 0;
  config_status_ = CONFIG_DEFAULTS_EMPTY;
  safe_ = false;
  telemetry_hz_ = 0;
  telemetry_seq_ = accel_seq_ = heartbeat_seq_ = event_seq_ = servo_targets_seq_ = 0;
  servo_targets_due_ = false;
  accel_on_ = false;
  accel_ready_ = false;
  telemetry_ready_ = false;
  journal_due_ = false;
  last_link_poll_us_ = 0;
  accel_period_us_ = static_cast<uint32_t>(ticks_for_rate(proto::kDefaultAccelRate)) * kTickUs;
  memset(accel_zero_q4_, 0, sizeof accel_zero_q4_);
  memset(accel_scale_q12_, 0, sizeof accel_scale_q12_);
  memset(&accel_frame_, 0, sizeof accel_frame_);
  accel_overflow_ = 0;
  session_id_ = 0;
  session_end_ = proto::SESSIONEND_NONE;
  journal_verify_errors_ = 0;
  nack_detail_ = 0;
  reboot_pending_ = false;
  reboot_at_us_ = 0;
  saving_ = false;
  proto::config_defaults(cfg_);
  sched_.configure(kTickUs, proto::kTickLateUs);
  task_telemetry_ = sched_.add_task(0, 0);
  task_heartbeat_ = sched_.add_task(kHeartbeatTicks, 1);
  task_journal_ = sched_.add_task(kJournalTicks, 3);
  task_accel_ = sched_.add_task(0, 0);
  task_servo_targets_ = sched_.add_task(kServoTargetsTicks, 5);
}

void Firmware::begin() {
  const uint32_t now = hal_.micros();
  // A delimiter first: a reset that cut a frame short leaves the host's decoder inside it, and
  // the boot event would be judged as that frame's rest (a CRC error, the event lost, and with
  // it the host's restoring of its session). Alone, it is an empty frame the host skips.
  const uint8_t delimiter = 0;
  hal_.serial_write(&delimiter, 1);
  send_event(proto::EVENTCODE_BOOT, hal_.reset_cause(), now);
  if (hal_.reset_cause() == HAL_RESET_WATCHDOG) {
    // The watchdog fired unasked: the firmware hung. A record of this boot for the host to read
    // and clear, not a condition that persists (a commanded reboot is HAL_RESET_REBOOT).
    faults_.raise(proto::FAULT_WATCHDOG_RESET);
    faults_.release(proto::FAULT_WATCHDOG_RESET);
  }

  // The stored config; a board that cannot trust it runs on the defaults and says so.
  proto::config_defaults(cfg_);
  config_status_ = store_.load(reinterpret_cast<uint8_t*>(&cfg_), sizeof cfg_, proto::kConfigLayoutVersion,
                               config_migrate_append_only);
  if (config_status_ != CONFIG_LOADED && config_status_ != CONFIG_MIGRATED) proto::config_defaults(cfg_);
  // Its CRC says the stored config is what was written, not that each value is sane (a NaN gain
  // divides, a NaN timeout converts to no integer): every value passes set_config's check, and
  // each that fails runs on its default.
  uint16_t first_bad = 0;
  const uint16_t n_bad = proto::config_sanitize(cfg_, &first_bad);
  if (config_status_is_fault(config_status_) || n_bad) {
    faults_.raise(proto::FAULT_CONFIG_INVALID);
    faults_.release(proto::FAULT_CONFIG_INVALID);  // latched for the host to see, not a present cause
  }
  if (n_bad) send_event(proto::EVENTCODE_CONFIG_VALUES_DEFAULTED, first_bad | (static_cast<uint32_t>(n_bad) << 16), now);
  if (config_status_ == CONFIG_MIGRATED) send_event(proto::EVENTCODE_CONFIG_MIGRATED, proto::kConfigLayoutVersion, now);
  else if (config_status_ != CONFIG_LOADED) send_event(proto::EVENTCODE_CONFIG_DEFAULTS, config_status_, now);
  static_assert(+CONFIG_DEFAULTS_EMPTY == +proto::CONFIGDEFAULTSREASON_EMPTY &&
                    +CONFIG_DEFAULTS_CORRUPT == +proto::CONFIGDEFAULTSREASON_CORRUPT &&
                    +CONFIG_DEFAULTS_VERSION == +proto::CONFIGDEFAULTSREASON_VERSION,
                "config_defaults' arg is the protocol's ConfigDefaultsReason");
  apply_config();
  telemetry_hz_ = static_cast<uint16_t>(cfg_.telemetry_rate);
  sched_.set_task_every(task_telemetry_, telemetry_hz_ ? ticks_for_rate(telemetry_hz_) : 0);

  // Where the joints were: after a normal power cycle they need no homing.
  JournalRecord rec;
  const bool restored = journal_.restore(&rec);
  for (uint8_t j = 0; j < info_.n_dc; ++j) {
    const int32_t count = hal_.encoder_count(j);
    const bool known = restored && (rec.flags & (1u << j));
    joints_[j].set_position(known ? rec.pos[j] : 0, count);
    if (known) known_mask_ |= static_cast<uint8_t>(1u << j);
    hal_.motor_set(j, 0);
    hal_.motor_enable(j, false);
  }
  if (restored) send_event(proto::EVENTCODE_JOURNAL_RESTORED, rec.seq, now);
  else send_event(proto::EVENTCODE_JOURNAL_EMPTY, 0, now);
  for (uint8_t s = 0; s < info_.n_servo; ++s) apply_servo(s);
  sched_.start(now);
}

void Firmware::apply_config() {
  for (uint8_t j = 0; j < proto::kMaxDcJoints; ++j) apply_joint_config(j);
  apply_board_config();
  for (uint8_t a = 0; a < proto::kAccelAxes; ++a) apply_accel_config(a);
  for (uint8_t s = 0; s < proto::kMaxServos; ++s) apply_servo_config(s);
}

namespace {
// The scalars apply_joint_config reads (the rest of them only apply_board_config does).
bool read_by_joints(uint8_t param) {
  switch (param) {
    case proto::CFG_TORQUE_I0:
    case proto::CFG_TORQUE_K:
    case proto::CFG_TORQUE_DEADZONE:
    case proto::CFG_TORQUE_SATURATION:
    case proto::CFG_CURRENT_FILTER:
    case proto::CFG_CURRENT_FILTER_LEN:
    case proto::CFG_ENCODER_FAULT_PWM:
    case proto::CFG_ENCODER_FAULT_TIME:
      return true;
    default:
      return false;
  }
}
}  // namespace

void Firmware::apply_config_of(uint8_t param, uint8_t index) {
  // Only the modules that read what set_config changed: one joint's (about 38 k cycles, where
  // every module took 184 k: 11.5 ms without a tick), one servo's, one axis's, the board's own,
  // every joint's for the scalars they share (tests: test_config_load.cpp).
  switch (proto::config_index(param)) {
    case proto::CONFIG_INDEX_DC_CHANNEL: apply_joint_config(index); break;
    case proto::CONFIG_INDEX_SERVO_CHANNEL: apply_servo_config(index); break;
    case proto::CONFIG_INDEX_ACCEL_AXIS: apply_accel_config(index); break;
    default:
      if (read_by_joints(param))
        for (uint8_t j = 0; j < proto::kMaxDcJoints; ++j) apply_joint_config(j);
      apply_board_config();
      break;
  }
}

void Firmware::apply_board_config() {
  LinkWatchdogConfig w;
  w.timeout_ms = static_cast<uint32_t>(cfg_.link_timeout * 1000.0f + 0.5f);
  w.action = static_cast<uint8_t>(cfg_.safe_state);
  w.hold_current_ma = static_cast<uint16_t>(cfg_.safe_current * 1000.0f + 0.5f);
  watchdog_.configure(w);

  JournalPolicy jp = journal_policy_defaults();
  jp.moving_interval_ms = static_cast<uint32_t>(cfg_.journal_interval * 1000.0f + 0.5f);
  journal_.configure(jp);

  const uint16_t every = ticks_for_rate(cfg_.accel_rate);
  accel_period_us_ = static_cast<uint32_t>(every) * kTickUs;
  sched_.set_task_every(task_accel_, accel_on_ ? every : 0);
}

void Firmware::apply_joint_config(uint8_t j) {
  JointConfig c = joint_config_defaults();
  c.counts_per_rad = cfg_.counts_per_rad[j];
  c.pos_min_rad = cfg_.pos_min[j];
  c.pos_max_rad = cfg_.pos_max[j];
  c.pos_kp = cfg_.pos_kp[j];
  c.pos_ki = cfg_.pos_ki[j];
  c.pos_kd = cfg_.pos_kd[j];
  c.cur_kp = cfg_.cur_kp[j];
  c.cur_ki = cfg_.cur_ki[j];
  c.current_limit_a = cfg_.current_limit[j];
  c.current_filter = static_cast<uint8_t>(cfg_.current_filter);
  c.current_filter_len = static_cast<uint8_t>(cfg_.current_filter_len);
  c.torque.i0_a = cfg_.torque_i0;
  c.torque.k_a_per_nm = cfg_.torque_k;
  c.torque.deadzone_nm = cfg_.torque_deadzone;
  c.torque.saturation_nm = cfg_.torque_saturation;
  joints_[j].configure(c);
  if (cfg_.counts_per_rad[j] != counts_per_rad_[j]) {
    // A new encoder scale must not move the joint: keep the position it had (restored from
    // the journal, or homed) at the encoder's present count.
    counts_per_rad_[j] = cfg_.counts_per_rad[j];
    if (j < info_.n_dc) joints_[j].set_position(joints_[j].position(), hal_.encoder_count(j));
  }

  ThermalConfig t = thermal_config_defaults();
  t.i_cont_a = cfg_.thermal_i_cont[j];
  t.tau_s = cfg_.thermal_tau[j];
  thermal_[j].configure(t);

  EncoderCheckConfig e = encoder_check_config_defaults();
  e.pwm_threshold = static_cast<int16_t>(cfg_.encoder_fault_pwm);
  e.time_ms = static_cast<uint16_t>(cfg_.encoder_fault_time * 1000.0f + 0.5f);
  e.stall_current_ma = stall_current_ma(cfg_.torque_i0, cfg_.torque_k);
  encoder_check_[j].configure(e);
}

void Firmware::apply_servo_config(uint8_t s) {
  ServoCalibration c = servo_calibration_defaults();
  c.pulse_at_zero_us = cfg_.servo_us_zero[s];
  c.us_per_rad = cfg_.servo_us_per_rad[s];
  servo_map_[s].configure(c);
  if (s < info_.n_servo) apply_servo(s);
}

void Firmware::apply_accel_config(uint8_t a) {
  accel_zero_q4_[a] = static_cast<int32_t>(cfg_.accel_zero[a] * 16.0f);
  accel_scale_q12_[a] = static_cast<int32_t>(cfg_.accel_scale[a] * 100.0f * 4096.0f);
}

void Firmware::apply_servo(uint8_t s) {
  hal_.servo_set_pulse_us(s, servo_map_[s].pulse_for_angle(servo_target_[s]));
}

uint8_t Firmware::state() const {
  if (faults_.latched() & kJointFaults) return proto::BOARDSTATE_FAULTED;
  if (safe_) return proto::BOARDSTATE_SAFE;
  return proto::BOARDSTATE_RUNNING;
}

void Firmware::all_joints_off() {
  // The drivers too, at once: a fault that latches at the end of a tick must not leave the drive
  // that tick wrote on until the next one (a faulted board drives nothing).
  for (uint8_t j = 0; j < info_.n_dc; ++j) {
    joints_[j].set_mode(JOINT_OFF);
    hal_.motor_set(j, 0);
    if (enabled_ticks_[j]) hal_.motor_enable(j, false);
    enabled_ticks_[j] = 0;
  }
}

void Firmware::enter_safe_state() {
  if (safe_) return;
  safe_ = true;
  for (uint8_t j = 0; j < info_.n_dc; ++j) {
    if (watchdog_.action() == LINK_SAFE_OFF || joints_[j].mode() == JOINT_OFF) {
      joints_[j].set_mode(JOINT_OFF);
    } else {
      joints_[j].set_mode(JOINT_POSITION);  // holds the present position
      joints_[j].set_current_cap(watchdog_.hold_current_ma());
    }
  }
  send_event(proto::EVENTCODE_SAFE_STATE, faults_.latched(), hal_.micros());
}

void Firmware::poll() {
  const uint32_t now = hal_.micros();
  const uint16_t lost = hal_.serial_rx_dropped();
  if (lost) {
    link_.count_rx_overflow(lost);
    faults_.raise(proto::FAULT_RX_OVERFLOW);
    faults_.release(proto::FAULT_RX_OVERFLOW);
  }

  if (sched_.poll(now)) {
    hal_.trace(HAL_TRACE_TICK_BEGIN);
    tick(now);
    hal_.trace(HAL_TRACE_TICK_END);
    sched_.tick_done(hal_.micros());
    if (sched_.task_due(task_telemetry_)) {
      hal_.trace(HAL_TRACE_TELEMETRY_BEGIN);
      snapshot_telemetry(now);
      hal_.trace(HAL_TRACE_TELEMETRY_END);
    }
    if (sched_.task_due(task_heartbeat_) && !telemetry_hz_) {
      proto::BoardHeartbeat hb;
      hb.board_time_us = now;
      hb.state = state();
      hb.faults = faults_.latched();
      link_.send_stream(hb, heartbeat_seq_);
    }
    if (sched_.task_due(task_accel_) && accel_on_) sample_accel(now);
    if (sched_.task_due(task_journal_)) journal_due_ = true;
    if (sched_.task_due(task_servo_targets_) && telemetry_hz_ && info_.n_servo) servo_targets_due_ = true;
  }
  // Commands one at a time, where one fits before the next tick, and after two periods without
  // whatever the time left: none waits longer than that.
  const uint32_t t = hal_.micros();  // after the tick, if one ran
  if (sched_.slack_us(t) >= kCommandSlackUs || static_cast<uint32_t>(t - last_link_poll_us_) >= 2u * sched_.period_us()) {
    link_.poll(*this, t, 255, true);
    last_link_poll_us_ = t;
  }
  background();

  // One EEPROM byte at a time, whoever has one waiting: never blocks the tick.
  const uint8_t ev = store_.poll();
  if (ev == CONFIG_SAVE_DONE) {
    saving_ = false;
    send_event(proto::EVENTCODE_CONFIG_SAVED, proto::kConfigLayoutVersion, now);
  } else if (ev == CONFIG_SAVE_FAILED) {
    saving_ = false;
    eeprom_failed(proto::EEPROMSTORE_CONFIG, now);
  }
  journal_.poll();
  if (!journal_.busy() && journal_.verify_errors() != journal_verify_errors_) {  // once per record
    journal_verify_errors_ = journal_.verify_errors();
    eeprom_failed(proto::EEPROMSTORE_JOURNAL, now);
  }

  if (reboot_pending_ && us_diff(now, reboot_at_us_) >= 0) {
    reboot_pending_ = false;
    hal_.reboot();
  }
  hal_.watchdog_kick();
}

void Firmware::tick(uint32_t now_us) {
  // Every joint's loops run on every tick (1 kHz). What changes slowly or only needs to be
  // noticed within milliseconds (driver DIAG, the thermal and encoder models, the fault bits
  // of the joint's conditions) runs for one joint per tick, so the tick's cost stays that of
  // the loops themselves (docs/firmware_control.md, cycle budget).
  const uint16_t dt = sched_.dt_us();
  const bool faulted = state() == proto::BOARDSTATE_FAULTED;
  JointInput in;
  in.dt_us = dt;
  for (uint8_t j = 0; j < info_.n_dc; ++j) {
    Joint& jt = joints_[j];
    if (faulted && jt.mode() != JOINT_OFF) jt.set_mode(JOINT_OFF);
    in.encoder_count = hal_.encoder_count(j);
    in.current_adc = hal_.adc_current(j);
    in.current_cap_ma = thermal_[j].current_cap_ma();
    SYNHAND_TRACE_INLINE(HAL_TRACE_JOINT_BEGIN);
    const int16_t pwm = jt.update(in);
    SYNHAND_TRACE_INLINE(HAL_TRACE_JOINT_END);
    // The driver's enable pin is written only when it changes: enabled_ticks_ is 0 exactly while
    // the driver is off (begin() leaves every driver off).
    const bool enable = jt.mode() != JOINT_OFF;
    const bool was_enabled = enabled_ticks_[j] != 0;
    if (enable) {
      if (enabled_ticks_[j] < 255) ++enabled_ticks_[j];
    } else {
      enabled_ticks_[j] = 0;
    }
    if (enable != was_enabled) hal_.motor_enable(j, enable);
    hal_.motor_set(j, enable ? pwm : 0);

    // Over-current must last kOvercurrentUpdates: a finger that swings free into its stop draws a
    // stall spike for the few ms the current loop needs to pull the drive back, which the
    // foldback already bounds; a current that stays high is the fault.
    if (jt.flags() & JOINT_FLAG_OVERCURRENT) {
      if (overcurrent_ticks_[j] < 255) ++overcurrent_ticks_[j];
    } else {
      overcurrent_ticks_[j] = 0;
    }
  }
  if (info_.n_dc) {
    // Two slots a joint, round robin: its over-current count and DIAG in both, its I²t model in
    // the first and its encoder check in the second, so each model runs every 2·n_dc ticks
    // (125 Hz on the fingers board: a 60 s thermal model and a 300 ms stall check need far less)
    // and a tick runs one of them.
    const uint8_t slot = round_robin_;
    if (++round_robin_ >= 2u * info_.n_dc) round_robin_ = 0;
    const uint8_t j = static_cast<uint8_t>(slot >> 1);
    const uint32_t f = kJointFaultNibble[j];  // encoder, over-current, thermal, driver: f << 0..3
    faults_.update(f << 1, overcurrent_ticks_[j] >= kOvercurrentUpdates);
    // The TB9051FTG holds DIAG low while disabled too: only an enabled driver's DIAG counts.
    if (enabled_ticks_[j] >= 2) faults_.update(f << 3, !hal_.motor_diag_ok(j));
    else faults_.release(f << 3);
    const uint32_t span32 = static_cast<uint32_t>(dt) * (2u * info_.n_dc);  // since the model's last run
    const uint16_t span = span32 > 0xFFFFu ? 0xFFFFu : static_cast<uint16_t>(span32);
    if (!(slot & 1u)) {
      thermal_[j].update(joints_[j].current_abs_ma(), span);
      faults_.update(f << 2, thermal_[j].tripped());
    } else {
      const bool stuck = encoder_check_[j].update(joints_[j].pwm(), joints_[j].current_abs_ma(),
                                                  hal_.encoder_count(j), hal_.encoder_invalid(j), span);
      faults_.update(f, stuck);
    }
  }
  check_faults(now_us);
}

void Firmware::check_faults(uint32_t now_us) {
  if (watchdog_.poll(now_us) == LINK_EVENT_LOST) {
    faults_.raise(proto::FAULT_LINK_TIMEOUT);
    if (session_end_ == proto::SESSIONEND_OPEN) session_end_ = proto::SESSIONEND_LINK_TIMEOUT;
    enter_safe_state();
  }
  const uint32_t fresh = faults_.take_new();
  if (fresh) {
    if (fresh & kJointFaults) all_joints_off();
    send_event(proto::EVENTCODE_FAULT, fresh, now_us);
  }
}

void Firmware::journal_positions(int16_t pos[kJournalJoints]) const {
  for (uint8_t j = 0; j < kJournalJoints; ++j) pos[j] = j < info_.n_dc ? joints_[j].position() : 0;
}

void Firmware::background() {
  // The frames and the journal's look, most urgent first, each begun only when it ends before
  // the next tick is due (docs/firmware_control.md, "Between the ticks"): the tick waits for
  // the piece of work in hand at most.
  for (;;) {
    const int32_t slack = sched_.slack_us(hal_.micros());
    if (accel_ready_) {
      if (slack < kAccelFrameSlackUs) return;
      send_accel();
    } else if (servo_targets_due_) {
      // Ahead of telemetry, whose frames the host completes with them: a frame sent after a
      // servo's set_position has the new target behind it on the host. Without room in the
      // transmit buffer it waits for the next pass (the host has no other copy of them).
      if (slack < kTelemetryFrameSlackUs || !send_servo_targets()) return;
    } else if (telemetry_ready_) {
      if (slack < kTelemetryFrameSlackUs) return;
      hal_.trace(HAL_TRACE_TELEMETRY_BEGIN);
      send_telemetry();
      hal_.trace(HAL_TRACE_TELEMETRY_END);
      hal_.trace(HAL_TRACE_STREAM_FRAME_DONE);
    } else if (journal_due_) {
      // The journal's 10 Hz look at the positions (a record it starts costs a command's time).
      if (slack < kCommandSlackUs) return;
      journal_due_ = false;
      int16_t pos[kJournalJoints];
      journal_positions(pos);
      journal_.tick(sched_.now_ms(), pos, known_mask_);
    } else {
      return;
    }
  }
}

void Firmware::snapshot_telemetry(uint32_t now_us) {
  // What the tick left, copied at its end: the heat percentage, which costs arithmetic, follows
  // with the frame between the ticks. Every field written once (no memset of the whole frame
  // first), straight into the frame (Link::Framed).
  if (telemetry_ready_) ++telemetry_seq_;  // the one not sent: a gap the host sees
  proto::Telemetry& t = telemetry_.m;
  t.board_time_us = now_us;
  t.state = state();
  t.faults = faults_.latched();
  // The joints in order through pointers (an index into joints_ is a multiply by its size), the
  // modes shifted in from the top.
  uint8_t modes = 0;
  const Joint* jt = joints_;
  int16_t* pos = t.position;
  int16_t* cur = t.current;
  int16_t* pwm = t.pwm;
  for (uint8_t j = 0; j < proto::kMaxDcJoints; ++j, ++jt) {
    modes = static_cast<uint8_t>(modes >> 2);
    if (j < info_.n_dc) {
      modes = static_cast<uint8_t>(modes | (jt->mode() << 6));
      *pos++ = jt->position();
      *cur++ = jt->current_ma();
      *pwm++ = jt->pwm();
    } else {
      *pos++ = *cur++ = *pwm++ = 0;
    }
  }
  t.modes = modes;
  telemetry_ready_ = true;
}

bool Firmware::send_servo_targets() {
  // The servos' targets, 0 for absent servos (set_position refuses them), as they stand: sent
  // between the ticks when they change (not in every telemetry frame: 8 bytes of ~50 there, and
  // not from the command's handler: a servo's set_position would cost 1 k cycles more). Still
  // due when the transmit buffer had no room (a dropped one counts in the stream's seq).
  proto::ServoTargets m;
  memcpy(m.target, servo_target_, sizeof servo_target_);
  servo_targets_due_ = !link_.send_stream(m, servo_targets_seq_);
  return !servo_targets_due_;
}

void Firmware::send_telemetry() {
  // The heat as it stands, then the frame whole: its COBS body and its check in one pass
  // (cobs_encode_crc32), straight into the transmit buffer.
  proto::Telemetry& t = telemetry_.m;
  for (uint8_t j = 0; j < proto::kMaxDcJoints; ++j) t.thermal[j] = j < info_.n_dc ? thermal_[j].heat_percent() : 0;
  telemetry_ready_ = false;
  link_.send_stream_framed(telemetry_, telemetry_seq_);
}

void Firmware::send_accel() {
  accel_ready_ = false;
  if (!link_.send_stream_framed(accel_frame_, accel_seq_))
    accel_overflow_ = static_cast<uint16_t>(accel_overflow_ + accel_frame_.m.count);
  accel_frame_.m.count = 0;
}

void Firmware::sample_accel(uint32_t now_us) {
  if (accel_ready_) send_accel();  // a full batch still waiting goes now, before it is overwritten
  if (accel_frame_.m.count == 0) {
    accel_frame_.m.t0_us = now_us;
    accel_frame_.m.dt_us = static_cast<uint16_t>(accel_period_us_);
  }
  for (uint8_t a = 0; a < proto::kAccelAxes; ++a) {
    // (counts - zero) · scale in 1e-2 m/s²: Q4 × Q12 >> 16 stays inside 32 bits (|d| ≤ 16368,
    // scale ≤ 100·4096), where a 64-bit product would cost the AVR hundreds of cycles.
    const int32_t d_q4 = (static_cast<int32_t>(hal_.adc_accel(a)) << 4) - accel_zero_q4_[a];
    const int32_t v = (d_q4 * accel_scale_q12_[a]) >> 16;
    accel_frame_.m.samples[accel_frame_.m.count * proto::kAccelAxes + a] = clamp16(v, -32767, 32767);
  }
  if (++accel_frame_.m.count == proto::kAccelSamplesPerFrame) {
    accel_frame_.m.overflow = accel_overflow_;
    accel_ready_ = true;  // sent between the ticks (background)
  }
}

void Firmware::eeprom_failed(uint8_t store, uint32_t now_us) {
  // A byte that did not read back: latched for the host (a record; the next write tries again).
  faults_.raise(proto::FAULT_EEPROM_ERROR);
  faults_.release(proto::FAULT_EEPROM_ERROR);
  send_event(proto::EVENTCODE_EEPROM_ERROR, store, now_us);
}

void Firmware::send_event(uint8_t code, uint32_t arg, uint32_t now_us) {
  proto::Event e;
  e.code = code;
  e.arg = arg;
  e.board_time_us = now_us;
  link_.send_stream(e, event_seq_);
}

// ---------------------------------------------------------------- handlers

void Firmware::frame_received(uint32_t now_us) {
  // The host is back: the condition is gone at once, so that the frame's own command (a
  // clear_faults, say) finds it gone. The fault stays latched, and the board in its safe state,
  // until the host clears it.
  const uint32_t silent_ms = watchdog_.silent_us(now_us) / 1000u;
  if (watchdog_.frame_received(now_us) == LINK_EVENT_RESTORED) {
    faults_.release(proto::FAULT_LINK_TIMEOUT);
    send_event(proto::EVENTCODE_LINK_RESTORED, silent_ms, now_us);
  }
}

uint8_t Firmware::on(const proto::Hello&, proto::HelloReply& r) {
  r.role = info_.role;
  r.fw_major = proto::kFirmwareMajor;
  r.fw_minor = proto::kFirmwareMinor;
  r.fw_patch = proto::kFirmwarePatch;
  r.build_id = info_.build_id;
  r.reset_cause = hal_.reset_cause();
  r.schema_hash = proto::kSchemaHash;
  r.n_dc = info_.n_dc;
  r.n_servo = info_.n_servo;
  r.has_accel = info_.has_accel ? 1 : 0;
  r.board_time_us = hal_.micros();
  return proto::ERROR_NONE;
}

void Firmware::on(const proto::Heartbeat&) {}

uint8_t Firmware::on(const proto::TimeSync& m, proto::TimeSyncReply& r) {
  r.host_time_us = m.host_time_us;
  r.board_time_us = hal_.micros();
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SetMode& m) {
  if (m.mode > proto::MODE_TORQUE) { nack_detail_ = kDetailNotAJoint; return proto::ERROR_OUT_OF_RANGE; }
  if (m.mask >> info_.n_dc) { nack_detail_ = first_joint_from(m.mask, info_.n_dc); return proto::ERROR_OUT_OF_RANGE; }
  if (m.mode != proto::MODE_OFF && !motion_allowed()) return proto::ERROR_FAULTED;
  for (uint8_t j = 0; j < info_.n_dc; ++j) {
    if (!(m.mask & (1u << j))) continue;
    if (joints_[j].mode() != m.mode) joints_[j].set_mode(m.mode);
    joints_[j].set_current_cap(kNoCurrentCap);
  }
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SetPosition& m) {
  if (!motion_allowed()) return proto::ERROR_FAULTED;
  for (uint8_t k = 0; k < proto::kMaxJoints; ++k) {
    if (!(m.mask & (1u << k))) continue;
    const bool dc = k < proto::kMaxDcJoints;
    if ((dc && k >= info_.n_dc) || (!dc && k - proto::kMaxDcJoints >= info_.n_servo)) { nack_detail_ = k; return proto::ERROR_OUT_OF_RANGE; }
    // Against the joint's own limits in the protocol's unit, the ones it would clamp to (the
    // config's pos_min/pos_max rounded to 1e-4 rad): integer compares, where the config's floats
    // cost about 0.3 k cycles a joint.
    if (dc && (m.target[k] < joints_[k].position_min() || m.target[k] > joints_[k].position_max())) {
      nack_detail_ = k;
      return proto::ERROR_OUT_OF_RANGE;
    }
  }
  for (uint8_t k = 0; k < proto::kMaxJoints; ++k) {
    if (!(m.mask & (1u << k))) continue;
    if (k < proto::kMaxDcJoints) {
      joints_[k].set_position_target(m.target[k]);
    } else {
      servo_target_[k - proto::kMaxDcJoints] = m.target[k];
      apply_servo(static_cast<uint8_t>(k - proto::kMaxDcJoints));
    }
  }
  if (m.mask >> proto::kMaxDcJoints) servo_targets_due_ = true;
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SetTorque& m) {
  if (!motion_allowed()) return proto::ERROR_FAULTED;
  if (m.mask >> info_.n_dc) { nack_detail_ = first_joint_from(m.mask, info_.n_dc); return proto::ERROR_OUT_OF_RANGE; }
  // A target beyond the stall torque is a host error, not something to clip quietly (eq 5.6
  // clips the achievable range itself).
  const int16_t stall = kStallTorqueLsb;
  for (uint8_t j = 0; j < info_.n_dc; ++j) {
    if (!(m.mask & (1u << j))) continue;
    if (m.torque[j] > stall || m.torque[j] < -stall) { nack_detail_ = j; return proto::ERROR_OUT_OF_RANGE; }
  }
  for (uint8_t j = 0; j < info_.n_dc; ++j)
    if (m.mask & (1u << j)) joints_[j].set_torque_target(m.torque[j]);
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::GetConfig& m, proto::ConfigValue& r) {
  float* v;
  float lo, hi;
  if (!proto::config_ref(cfg_, m.param, m.index, &v, &lo, &hi)) { nack_detail_ = m.param; return proto::ERROR_BAD_PARAM; }
  r.param = m.param;
  r.index = m.index;
  r.value = *v;
  r.min = lo;
  r.max = hi;
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SetConfig& m) {
  if (saving_) return proto::ERROR_BUSY;  // the stored CRC covers the bytes as they are written
  const uint8_t e = proto::config_set(cfg_, m.param, m.index, m.value);
  if (e != proto::ERROR_NONE) { nack_detail_ = m.param; return e; }
  apply_config_of(m.param, m.index);
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SaveConfig&) {
  if (saving_ || store_.busy()) return proto::ERROR_BUSY;
  if (!store_.save(reinterpret_cast<const uint8_t*>(&cfg_), sizeof cfg_, proto::kConfigLayoutVersion))
    return proto::ERROR_BUSY;
  saving_ = true;
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::GetFaults&, proto::Faults& r) {
  r.latched = faults_.latched();
  r.active = faults_.active();
  r.state = state();
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::ClearFaults& m) {
  const uint32_t cleared = faults_.clear(m.mask);
  if (!(faults_.latched() & proto::FAULT_LINK_TIMEOUT) && !watchdog_.lost()) {
    if (safe_) {
      for (uint8_t j = 0; j < info_.n_dc; ++j) joints_[j].set_current_cap(kNoCurrentCap);
    }
    safe_ = false;
  }
  send_event(proto::EVENTCODE_FAULTS_CLEARED, cleared, hal_.micros());
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SetTelemetry& m) {
  if (m.rate_hz > proto::kTelemetryMaxHz) return proto::ERROR_OUT_OF_RANGE;
  telemetry_hz_ = m.rate_hz;
  sched_.set_task_every(task_telemetry_, m.rate_hz ? ticks_for_rate(m.rate_hz) : 0);
  if (info_.n_servo) servo_targets_due_ = true;
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SetAccelStream& m) {
  if (!info_.has_accel) return proto::ERROR_UNSUPPORTED;
  if (m.on > 1) return proto::ERROR_OUT_OF_RANGE;
  accel_on_ = m.on != 0;
  if (accel_ready_) send_accel();  // the full batch still waiting, before the count restarts
  accel_frame_.m.count = 0;
  sched_.set_task_every(task_accel_, accel_on_ ? ticks_for_rate(cfg_.accel_rate) : 0);
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::Reboot&) {
  // Reset a little later, so that the ACK leaves the transmit buffer first.
  reboot_at_us_ = hal_.micros() + 5000;
  reboot_pending_ = true;
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::SetZero& m) {
  if (m.mask >> info_.n_dc) { nack_detail_ = first_joint_from(m.mask, info_.n_dc); return proto::ERROR_OUT_OF_RANGE; }
  for (uint8_t j = 0; j < info_.n_dc; ++j) {
    if (!(m.mask & (1u << j))) continue;
    joints_[j].set_position(0, hal_.encoder_count(j));
    known_mask_ |= static_cast<uint8_t>(1u << j);
  }
  int16_t pos[kJournalJoints];
  journal_positions(pos);
  journal_.write_now(sched_.now_ms(), pos, known_mask_);  // a new zero is worth recording now
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::LoadDefaults&) {
  if (saving_) return proto::ERROR_BUSY;
  proto::config_defaults(cfg_);
  apply_config();
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::GetStats&, proto::Stats& r) {
  const LinkStats& s = link_.stats();
  const SchedulerStats& t = sched_.stats();
  r.rx_frames = s.rx_frames;
  r.rx_crc_errors = s.rx_crc_errors;
  r.rx_framing_errors = s.rx_framing_errors;
  r.rx_overflows = s.rx_overflows;
  r.duplicates = s.duplicates;
  r.commands_run = s.commands_run;
  r.commands_refused = s.commands_refused;
  r.tx_dropped = s.tx_dropped;
  r.tick_overruns = t.overruns;
  r.tick_max_us = t.max_busy_us;
  r.ticks_late = t.late;
  r.ticks_skipped = t.missed;
  r.tick_max_late_us = t.max_late_us;
  r.eeprom_writes = store_.bytes_written() + journal_.bytes_written();
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::OpenSession& m, proto::Session& r) {
  if (m.session_id == 0) return proto::ERROR_OUT_OF_RANGE;
  // A new host's commands are not retransmissions of the last host's, whatever their seq: its
  // session starts with an empty duplicate filter. The same id again is that host reconnecting,
  // whose retransmissions the filter must still recognise.
  if (m.session_id != session_id_) link_.forget_commands();
  r.previous_id = session_id_;
  r.previous_end = session_end_;
  r.state = state();
  r.faults = faults_.latched();
  session_id_ = m.session_id;
  session_end_ = proto::SESSIONEND_OPEN;
  if (info_.n_servo) servo_targets_due_ = true;  // a new host: its first telemetry frames need them
  return proto::ERROR_NONE;
}

uint8_t Firmware::on(const proto::CloseSession&) {
  // The host leaves on purpose: nothing moves without it, and its silence from now on is no fault.
  all_joints_off();
  watchdog_.disarm();
  if (session_end_ == proto::SESSIONEND_OPEN) session_end_ = proto::SESSIONEND_CLOSED;
  return proto::ERROR_NONE;
}

}  // namespace synhand
