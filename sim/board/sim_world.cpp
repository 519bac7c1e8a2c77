// sim_world.cpp — stepping the boards, their plant and their resets.
#include "board/sim_world.h"

#include "core/generated/protocol.h"

namespace synhand {
namespace sim {

SimWorld::SimWorld(uint64_t seed, const std::string& eeprom_dir, bool fingers, bool thumb)
    : seed_(seed), eeprom_dir_(eeprom_dir), cfg_(plant::default_world_config()) {
  cfg_.seed = seed;
  world_.reset(new plant::World(cfg_));
  const bool want[2] = {fingers, thumb};
  for (int i = 0; i < 2; ++i) {
    if (!want[i]) continue;
    SimBoard& b = boards_[i];
    b.role = static_cast<uint8_t>(i + 1);
    const bool thumb_board = b.role == proto::ROLE_THUMB;
    b.info.role = b.role;
    b.info.n_dc = thumb_board ? 3 : 4;
    b.info.n_servo = thumb_board ? 1 : 4;
    b.info.has_accel = thumb_board;
    b.info.build_id = 0x51A0000u | b.role;  // "SIM" builds
    const std::string path = eeprom_dir_.empty() ? "" : eeprom_dir_ + (thumb_board ? "/thumb.eeprom" : "/fingers.eeprom");
    b.plant.attach(world_.get(), i);
    b.hal.reset(new SimHal(b.plant, b.info.has_accel, path, seed_ * 2 + i));
    present_[i] = true;
    boot(b, HAL_RESET_POWER_ON);
  }
}

SimBoard* SimWorld::board(uint8_t role) {
  if (role < 1 || role > 2 || !present_[role - 1]) return nullptr;
  return &boards_[role - 1];
}

void SimWorld::boot(SimBoard& b, uint8_t cause) {
  b.hal->on_reset(cause);
  b.hal->set_time_us(t_us_);
  b.hal->restart_clock();
  b.hal->start_io_at(t_us_);
  b.hal->watchdog_kick();
  b.fw.reset(new Firmware(*b.hal, b.info));
  b.fw->begin();
}

void SimWorld::rebuild_world() {
  world_.reset(new plant::World(cfg_));
  for (int i = 0; i < 2; ++i) {
    if (!present_[i]) continue;
    boards_[i].plant.attach(world_.get(), i);
    boot(boards_[i], HAL_RESET_POWER_ON);
  }
}

void SimWorld::reset_board(uint8_t role, uint8_t cause) {
  SimBoard* b = board(role);
  if (b) boot(*b, cause);
}

void SimWorld::step_us(uint64_t us) {
  const uint64_t end = t_us_ + us;
  while (t_us_ < end) {
    const uint64_t dt = (end - t_us_) < kStepUs ? (end - t_us_) : kStepUs;
    t_us_ += dt;
    world_->step(dt * 1e-6);
    for (int i = 0; i < 2; ++i) {
      if (!present_[i]) continue;
      SimBoard& b = boards_[i];
      b.hal->set_time_us(t_us_);
      b.hal->advance_io(t_us_);
      if (b.hal->power_cut_fired()) {
        boot(b, HAL_RESET_POWER_ON);
        continue;
      }
      b.fw->poll();
      if (b.hal->reboot_requested()) {
        boot(b, HAL_RESET_REBOOT);
      } else if (t_us_ - b.hal->last_kick_us() > kHardwareWatchdogUs) {
        boot(b, HAL_RESET_WATCHDOG);
      }
    }
  }
}

}  // namespace sim
}  // namespace synhand
