// firmware.h — the board application: protocol handlers, the fixed-rate control tick,
// telemetry, accelerometer streaming, the stored config and joint journal, and safety.
// One instance per board; it touches hardware only through Hal, so the simulator can run
// two of them side by side in one process.
//
// Board states: RUNNING; SAFE (the host fell silent: joints hold with a limited current, or
// are off, per config safe_state, until the host clears link_timeout); FAULTED (a joint
// fault latched: encoder, over-current, thermal or driver — every DC joint is off until the
// host clears it and its cause is gone). Faults stay readable in every state.
#pragma once
#include <stdint.h>

#include "core/app/board_info.h"
#include "core/control/joint.h"
#include "core/control/scheduler.h"
#include "core/control/servo_map.h"
#include "core/generated/protocol.h"
#include "core/hal.h"
#include "core/link/link.h"
#include "core/safety/encoder_check.h"
#include "core/safety/faults.h"
#include "core/safety/link_watchdog.h"
#include "core/safety/thermal.h"
#include "core/storage/config_store.h"
#include "core/storage/eeprom.h"
#include "core/storage/journal.h"

namespace synhand {

class Firmware {
 public:
  Firmware(Hal& hal, const BoardInfo& info);

  // Loads the stored config and joint state, reports the boot; call once.
  void begin();
  // Call as often as possible: reads the clock once and runs whatever is due.
  void poll();

  // ---- protocol handlers (called by proto::dispatch through the Link) ----
  // Every valid frame, before its handler: feeds the link watchdog.
  void frame_received(uint32_t now_us);
  uint8_t on(const proto::Hello& m, proto::HelloReply& r);
  void on(const proto::Heartbeat& m);
  uint8_t on(const proto::TimeSync& m, proto::TimeSyncReply& r);
  uint8_t on(const proto::SetMode& m);
  uint8_t on(const proto::SetPosition& m);
  uint8_t on(const proto::SetTorque& m);
  uint8_t on(const proto::GetConfig& m, proto::ConfigValue& r);
  uint8_t on(const proto::SetConfig& m);
  uint8_t on(const proto::SaveConfig& m);
  uint8_t on(const proto::GetFaults& m, proto::Faults& r);
  uint8_t on(const proto::ClearFaults& m);
  uint8_t on(const proto::SetTelemetry& m);
  uint8_t on(const proto::SetAccelStream& m);
  uint8_t on(const proto::Reboot& m);
  uint8_t on(const proto::SetZero& m);
  uint8_t on(const proto::LoadDefaults& m);
  uint8_t on(const proto::GetStats& m, proto::Stats& r);
  uint8_t on(const proto::OpenSession& m, proto::Session& r);
  uint8_t on(const proto::CloseSession& m);
  void send_ack(uint16_t seq, uint8_t msg) { link_.send_ack(seq, msg, state()); }
  template <class M>
  void send_reply(uint16_t seq, const M& m) { link_.send_reply(seq, m); }
  void set_nack_detail(uint8_t d) { nack_detail_ = d; }
  uint8_t nack_detail() const { return nack_detail_; }

  // ---- state, for tests and the simulator ----
  uint8_t state() const;
  uint32_t faults_latched() const { return faults_.latched(); }
  uint32_t faults_active() const { return faults_.active(); }
  const proto::Config& config() const { return cfg_; }
  const Link& link() const { return link_; }
  const Joint& joint(uint8_t j) const { return joints_[j]; }
  const Scheduler& scheduler() const { return sched_; }
  uint8_t config_status() const { return config_status_; }

 private:
  void tick(uint32_t now_us);
  void apply_config();                                   // every module from cfg_
  void apply_config_of(uint8_t param, uint8_t index);    // the modules that read this parameter
  void apply_joint_config(uint8_t j);
  void apply_board_config();
  void apply_servo_config(uint8_t s);
  void apply_accel_config(uint8_t a);
  void apply_servo(uint8_t s);
  void check_faults(uint32_t now_us);
  void enter_safe_state();
  void all_joints_off();
  void background();
  void snapshot_telemetry(uint32_t now_us);
  void send_telemetry();
  void send_accel();
  bool send_servo_targets();  // false: no room, still due
  void sample_accel(uint32_t now_us);
  void send_event(uint8_t code, uint32_t arg, uint32_t now_us);
  void eeprom_failed(uint8_t store, uint32_t now_us);  // store: proto EepromStore
  void journal_positions(int16_t pos[kJournalJoints]) const;
  bool motion_allowed() const { return state() == proto::BOARDSTATE_RUNNING; }

  Hal& hal_;
  BoardInfo info_;
  Link link_;
  proto::Config cfg_;
  HalEeprom eeprom_;
  ConfigStore store_;
  Journal journal_;
  Scheduler sched_;
  Faults faults_;
  LinkWatchdog watchdog_;

  Joint joints_[proto::kMaxDcJoints];
  ThermalModel thermal_[proto::kMaxDcJoints];
  EncoderCheck encoder_check_[proto::kMaxDcJoints];
  uint8_t enabled_ticks_[proto::kMaxDcJoints];  // ticks since the driver was enabled (saturates)
  uint8_t overcurrent_ticks_[proto::kMaxDcJoints];  // consecutive joint updates above current_limit
  int16_t servo_target_[proto::kMaxServos];     // 1e-4 rad
  ServoMap servo_map_[proto::kMaxServos];
  float counts_per_rad_[proto::kMaxDcJoints];    // the scale the joints were last configured with
  uint8_t known_mask_;                           // DC joints whose position is known (homed/restored)
  uint8_t round_robin_;                          // the slot of the slow checks this tick (2 a joint)
  uint8_t config_status_;
  bool safe_;

  // Lower-rate tasks, as scheduler task indices.
  uint8_t task_telemetry_, task_heartbeat_, task_journal_, task_accel_, task_servo_targets_;
  uint16_t telemetry_hz_;

  // The telemetry frame's message, behind room for its header (Link::send_stream_framed), and
  // whether it holds a snapshot not sent yet.
  Link::Framed<proto::Telemetry> telemetry_;
  bool telemetry_ready_;

  // Stream counters (the frame seq of each stream).
  uint16_t telemetry_seq_;
  uint16_t accel_seq_;
  uint16_t heartbeat_seq_;
  uint16_t event_seq_;
  uint16_t servo_targets_seq_;
  bool servo_targets_due_;  // servo_targets to send between the ticks (changed, asked, periodic, or no room last time)

  // Accelerometer batching: the scale is applied in the integer domain.
  bool accel_on_;
  uint32_t accel_period_us_;
  int32_t accel_zero_q4_[proto::kAccelAxes];   // counts·16
  int32_t accel_scale_q12_[proto::kAccelAxes]; // 1e-2 m/s² per count, ·4096
  Link::Framed<proto::AccelBulk> accel_frame_;  // the batch being filled (sent whole between the ticks)
  bool accel_ready_;                             // full, waiting to be sent
  bool journal_due_;                             // the journal's tick, waiting for time
  uint32_t last_link_poll_us_;
  uint16_t accel_overflow_;

  // The host session (open_session): its id (0 before the first since boot) and how it stands
  // or ended (SessionEnd), for the next session's reply.
  uint32_t session_id_;
  uint8_t session_end_;
  uint16_t journal_verify_errors_;  // as last seen: a change is an EEPROM error to report

  uint8_t nack_detail_;
  bool reboot_pending_;
  uint32_t reboot_at_us_;
  bool saving_;
};

}  // namespace synhand
