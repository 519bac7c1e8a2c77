// harness.cpp — synhand-simavr: the real board images on simulated ATmega2560s, closing their loops through one plant.
//
//   synhand-simavr --fingers build/avr/synhand-fingers.elf --thumb build/avr/synhand-thumb.elf
//                  [--eeprom-dir DIR] [--plant FILE] [--seed N] [--pty] [--stats FILE] [--control] ...
//
// Both cores and the plant advance in slices of --slice-cycles (1000 = 62.5 us): core A, core B,
// then the plant, then the pins. Time is paced to the wall clock (--speed, 0 = as fast as it
// goes). On start it prints one line per endpoint ("<role> tcp 127.0.0.1 <port>",
// "<role> pty <path>") and then "ready"; with --control it takes commands on stdin, one per line,
// and answers each with one line starting "ok" or "err" (docs/simavr.md lists them).
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mcu_board.h"
#include "pin_map.h"
#include "plant/world.h"
#include "plant_config.h"

using synhand::simavr::BoardOptions;
using synhand::simavr::McuBoard;

namespace {

const double kFcpu = 16e6;
volatile sig_atomic_t g_stop = 0;
volatile sig_atomic_t g_dump = 0;

void on_signal(int sig) {
  if (sig == SIGUSR1) g_dump = 1;
  else g_stop = 1;
}

double mono_s() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

double cpu_s() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

struct Options {
  std::string elf[2];  // fingers, thumb
  std::string eeprom_dir;
  std::string plant;
  std::string stats;
  double stats_period_s = 0;
  uint64_t seed = 1;
  bool tcp = true;
  bool pty = false;
  int port[2] = {0, 0};
  double speed = 1.0;
  uint64_t slice = 1000;
  uint64_t io_cycles = 4000;
  uint32_t eeprom_write_us = SYNHAND_EEPROM_WRITE_US;
  bool exit_on_close = false;
  bool reset_on_connect = false;
  bool control = false;
  bool strict_level_int = false;
  double duration_s = 0;
  std::string profile;  // prefix of the flat cycle profiles (PREFIX.<role>.prof)
  std::string profile_span;  // "" = every cycle; else one marker span's own cycles
};

void usage(FILE* f) {
  fprintf(f,
          "usage: synhand-simavr [--fingers ELF] [--thumb ELF] [options]\n"
          "  --eeprom-dir DIR        persist each board's EEPROM in DIR/<role>.eeprom\n"
          "  --eeprom-write-us N     EEPROM byte write time (default 3300, the chip's; 0 = simavr's instant)\n"
          "  --plant FILE            plant set-up (seed, dc channels; see sim/avr/plant_config.h)\n"
          "  --seed N                plant and line-noise seed (default 1)\n"
          "  --no-tcp | --port-fingers N | --port-thumb N   TCP endpoints on 127.0.0.1 (default: OS-chosen ports)\n"
          "  --pty                   also serve each board on a pseudo-terminal\n"
          "  --speed X               simulated seconds per wall second (default 1; 0 = unpaced)\n"
          "  --slice-cycles N        cycles per core between plant steps (default 1000 = 62.5 us)\n"
          "  --io-us N               host I/O and pacing every N us of simulated time (default 250)\n"
          "  --stats FILE            write timing statistics as JSON at exit (and on SIGUSR1, 'stats')\n"
          "  --stats-period S        ... and every S wall seconds\n"
          "  --duration S            stop after S simulated seconds\n"
          "  --control               take commands on stdin; exit when it closes\n"
          "  --reset-on-connect      a new TCP client resets its board (a Mega's DTR auto-reset)\n"
          "  --exit-on-close         exit when a TCP client disconnects\n"
          "  --strict-level-int      keep simavr's per-cycle re-check of low INTn pins (slow)\n"
          "  --profile PREFIX        write PREFIX.<role>.prof, cycles per program address (also from\n"
          "                          $SYNHAND_SIMAVR_PROFILE); tools/profile_avr.py sums them per function\n"
          "  --profile-span SPAN     profile only inside one span of a marker image, ISRs excluded: tick,\n"
          "                          joint, telemetry, command or poll (also from $SYNHAND_SIMAVR_PROFILE_SPAN)\n");
}

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        fprintf(stderr, "synhand-simavr: %s needs a value\n", what);
        exit(2);
      }
      return argv[++i];
    };
    if (a == "--fingers") o->elf[0] = val("--fingers");
    else if (a == "--thumb") o->elf[1] = val("--thumb");
    else if (a == "--eeprom-dir") o->eeprom_dir = val("--eeprom-dir");
    else if (a == "--eeprom-write-us") o->eeprom_write_us = static_cast<uint32_t>(atol(val("--eeprom-write-us")));
    else if (a == "--plant") o->plant = val("--plant");
    else if (a == "--seed") o->seed = strtoull(val("--seed"), nullptr, 0);
    else if (a == "--no-tcp") o->tcp = false;
    else if (a == "--port-fingers") o->port[0] = atoi(val("--port-fingers"));
    else if (a == "--port-thumb") o->port[1] = atoi(val("--port-thumb"));
    else if (a == "--pty") o->pty = true;
    else if (a == "--speed") o->speed = atof(val("--speed"));
    else if (a == "--slice-cycles") o->slice = strtoull(val("--slice-cycles"), nullptr, 0);
    else if (a == "--io-us") o->io_cycles = strtoull(val("--io-us"), nullptr, 0) * 16;
    else if (a == "--stats") o->stats = val("--stats");
    else if (a == "--stats-period") o->stats_period_s = atof(val("--stats-period"));
    else if (a == "--duration") o->duration_s = atof(val("--duration"));
    else if (a == "--control") o->control = true;
    else if (a == "--reset-on-connect") o->reset_on_connect = true;
    else if (a == "--exit-on-close") o->exit_on_close = true;
    else if (a == "--strict-level-int") o->strict_level_int = true;
    else if (a == "--profile") o->profile = val("--profile");
    else if (a == "--profile-span") o->profile_span = val("--profile-span");
    else if (a == "-h" || a == "--help") {
      usage(stdout);
      exit(0);
    } else {
      fprintf(stderr, "synhand-simavr: unknown option %s\n", a.c_str());
      usage(stderr);
      return false;
    }
  }
  if (o->elf[0].empty() && o->elf[1].empty()) {
    fprintf(stderr, "synhand-simavr: give --fingers and/or --thumb\n");
    return false;
  }
  if (o->slice < 16 || o->io_cycles < o->slice) o->io_cycles = o->slice < 16 ? 16 : o->slice;
  if (o->slice < 16) o->slice = 16;
  return true;
}

class Harness {
 public:
  explicit Harness(const Options& o) : o_(o) {}

  bool start() {
    synhand::plant::WorldConfig cfg = synhand::plant::default_world_config();
    cfg.seed = o_.seed;
    std::string err;
    if (!o_.plant.empty() && !synhand::simavr::load_plant_config(o_.plant, &cfg, &err)) {
      fprintf(stderr, "synhand-simavr: %s\n", err.c_str());
      return false;
    }
    world_.reset(new synhand::plant::World(cfg));
    const synhand::simavr::BoardPins* maps[2] = {&synhand::simavr::fingers_pins(), &synhand::simavr::thumb_pins()};
    for (int i = 0; i < 2; ++i) {
      if (o_.elf[i].empty()) continue;
      BoardOptions bo;
      bo.elf = o_.elf[i];
      bo.eeprom_path = o_.eeprom_dir.empty() ? "" : o_.eeprom_dir + "/" + maps[i]->name + ".eeprom";
      bo.eeprom_write_us = o_.eeprom_write_us;
      bo.strict_level_int = o_.strict_level_int;
      if (!o_.profile.empty()) bo.profile_path = o_.profile + "." + maps[i]->name + ".prof";
      if (!o_.profile_span.empty()) bo.profile_span = synhand::simavr::MarkerStats::span_by_name(o_.profile_span);
      bo.seed = cfg.seed;
      board_[i].reset(new McuBoard(*maps[i], world_.get(), bo));
      if (!board_[i]->load(&err)) {
        fprintf(stderr, "synhand-simavr: %s: %s\n", maps[i]->name, err.c_str());
        return false;
      }
      if (o_.tcp && !board_[i]->bridge().listen_tcp(o_.port[i], &err)) {
        fprintf(stderr, "synhand-simavr: %s: %s\n", maps[i]->name, err.c_str());
        return false;
      }
      if (o_.pty && !board_[i]->bridge().open_pty(&err)) {
        fprintf(stderr, "synhand-simavr: %s: %s\n", maps[i]->name, err.c_str());
        return false;
      }
    }
    for (int i = 0; i < 2; ++i) {
      if (!board_[i]) continue;
      if (o_.tcp) printf("%s tcp 127.0.0.1 %d\n", board_[i]->name(), board_[i]->bridge().tcp_port());
      if (o_.pty) printf("%s pty %s\n", board_[i]->name(), board_[i]->bridge().pty_path().c_str());
    }
    printf("ready\n");
    fflush(stdout);
    return true;
  }

  int run() {
    wall0_ = mono_s();
    double last_save = wall0_, last_stats = wall0_;
    const double dt = o_.slice / kFcpu;
    const uint64_t end = o_.duration_s > 0 ? static_cast<uint64_t>(o_.duration_s * kFcpu) : UINT64_MAX;
    while (!g_stop && t_ < end) {
      t_ += o_.slice;
      for (auto& b : board_) {
        if (b) b->run_until(t_);
      }
      for (auto& b : board_) {
        if (b) b->apply_outputs();
      }
      world_->step(dt);
      for (auto& b : board_) {
        if (b) b->update_inputs(o_.slice);
      }
      if (t_ - last_io_ >= o_.io_cycles) {
        last_io_ = t_;
        io_and_pace();
        const double now = mono_s();
        if (now - last_save > 1.0) {
          last_save = now;
          for (auto& b : board_) {
            if (b && b->eeprom_dirty()) b->save_eeprom();
          }
        }
        if ((o_.stats_period_s > 0 && now - last_stats > o_.stats_period_s) || g_dump) {
          last_stats = now;
          g_dump = 0;
          if (!o_.stats.empty()) write_stats(o_.stats);
        }
      }
    }
    for (auto& b : board_) {
      if (b) b->save_eeprom();
    }
    if (!o_.stats.empty()) write_stats(o_.stats);
    return 0;
  }

 private:
  void io_and_pace() {
    for (;;) {
      std::vector<pollfd> fds;
      for (auto& b : board_) {
        if (b) b->bridge().poll_fds(&fds);
      }
      if (o_.control && !stdin_closed_) fds.push_back(pollfd{0, POLLIN, 0});
      double wait = 0;
      if (o_.speed > 0) {
        const double target = wall0_ + (t_ / kFcpu) / o_.speed;
        const double now = mono_s();
        wait = target - now;
        // More than 50 ms behind: let the simulation lag instead of racing to catch up, which
        // would hand the host bursts of board time.
        if (wait < -0.05) {
          lag_s_ += -wait - 0.05;
          wall0_ += -wait - 0.05;
          wait = 0;
        }
      }
      timespec ts;
      ts.tv_sec = wait > 0 ? static_cast<time_t>(wait) : 0;
      ts.tv_nsec = wait > 0 ? static_cast<long>((wait - ts.tv_sec) * 1e9) : 0;
      const int n = ppoll(fds.data(), fds.size(), &ts, nullptr);
      if (n < 0 && errno != EINTR) break;
      service();
      if (g_stop || wait <= 0 || n == 0) break;
    }
  }

  void service() {
    for (auto& b : board_) {
      if (!b) continue;
      const synhand::simavr::SerialBridge::Events ev = b->bridge().service(&b->from_host());
      if (ev.connected) {
        ++connections_;
        if (o_.reset_on_connect) b->reset(2);
      }
      if (ev.disconnected && o_.exit_on_close) g_stop = 1;
      b->feed_uart();
    }
    if (o_.control && !stdin_closed_) read_control();
  }

  void read_control() {
    char buf[4096];
    for (;;) {
      pollfd p{0, POLLIN, 0};
      if (poll(&p, 1, 0) <= 0) return;
      const ssize_t k = read(0, buf, sizeof buf);
      if (k <= 0) {
        // The process that started us is gone: so are we (no orphaned simulators).
        stdin_closed_ = true;
        g_stop = 1;
        return;
      }
      line_.append(buf, static_cast<size_t>(k));
      size_t nl;
      while ((nl = line_.find('\n')) != std::string::npos) {
        const std::string cmd = line_.substr(0, nl);
        line_.erase(0, nl + 1);
        command(cmd);
      }
    }
  }

  McuBoard* board_named(const std::string& s) {
    if (s == "fingers" || s == "1") return board_[0].get();
    if (s == "thumb" || s == "2") return board_[1].get();
    return nullptr;
  }

  void reply(const std::string& s) {
    fputs(s.c_str(), stdout);
    fputc('\n', stdout);
    fflush(stdout);
  }

  void command(const std::string& line) {
    std::istringstream in(line);
    std::string c;
    if (!(in >> c)) return;
    if (c == "reset") {
      std::string role;
      int cause = 2;
      in >> role >> cause;
      McuBoard* b = board_named(role);
      if (!b || (cause != 1 && cause != 2)) return reply("err reset <role> [1 power-on | 2 external]");
      b->reset(cause);
      b->from_host().clear();
      return reply("ok");
    }
    if (c == "unplug") {
      // The host side of the cable goes: the connection breaks (the board keeps running).
      std::string role;
      in >> role;
      McuBoard* b = board_named(role);
      if (!b) return reply("err unplug <role>");
      b->bridge().drop_client();
      b->from_host().clear();
      return reply("ok");
    }
    if (c == "noise") {
      std::string role;
      synhand::simavr::Noise n;
      in >> role >> n.corrupt >> n.drop >> n.duplicate;
      McuBoard* b = board_named(role);
      if (!b) return reply("err noise <role> <p_corrupt> <p_drop> <p_duplicate>");
      b->set_noise(n);
      return reply("ok");
    }
    if (c == "eeprom-write-us") {
      std::string role;
      long us = -1;
      in >> role >> us;
      McuBoard* b = board_named(role);
      if (!b || us < 0) return reply("err eeprom-write-us <role> <us>");
      b->set_eeprom_write_us(static_cast<uint32_t>(us));
      return reply("ok");
    }
    if (c == "stats") {
      std::string path;
      in >> path;
      if (path.empty()) path = o_.stats;
      if (path.empty()) return reply("err stats <file> (or start with --stats FILE)");
      if (!write_stats(path)) return reply("err cannot write " + path);
      return reply("ok");
    }
    if (c == "stats-reset") {
      for (auto& b : board_) {
        if (b) b->reset_stats();
      }
      wall_stats0_ = mono_s();
      cpu_stats0_ = cpu_s();
      t_stats0_ = t_;
      return reply("ok");
    }
    if (c == "inject") {
      // The native simulator's fault kinds (sim/board/sim_api.h synsim_inject), on the shared plant.
      std::string role, kind;
      int ch = -1, on = 1;
      in >> role >> ch >> kind >> on;
      McuBoard* b = board_named(role);
      if (!b || ch < 0 || ch >= synhand::plant::kDcChannels)
        return reply("err inject <role> <ch> encoder_disconnect|encoder_swap|motor_stall|current_sense|driver_fault [on]");
      const int pb = b->pins().plant_board;
      if (kind == "encoder_disconnect") world_->inject_encoder_disconnect(pb, ch, on != 0);
      else if (kind == "encoder_swap") world_->inject_encoder_swap(pb, ch, on != 0);
      else if (kind == "motor_stall") world_->inject_motor_stall(pb, ch, on != 0);
      else if (kind == "current_sense") world_->inject_current_sense_fault(pb, ch, static_cast<synhand::plant::SenseFault>(on));
      else if (kind == "driver_fault") world_->inject_driver_fault(pb, ch, on != 0);
      else return reply("err unknown fault kind '" + kind + "'");
      return reply("ok");
    }
    // The world and the arm, as the native simulator's synsim_set_object, synsim_release_object,
    // synsim_wrist_trajectory, synsim_stop_wrist, synsim_wrist_idle and synsim_object_truth.
    if (c == "object") {
      synhand::plant::ObjectParams o = world_->config().object;
      int n = -1;
      in >> o.mass_kg >> o.mu_static >> o.mu_kinetic >> o.drop_slip_m >> n;
      const char* usage = "err object <mass_kg> <mu_s> <mu_k> <drop_slip_m> <n> {<role> <ch> <angle_rad> <lever_m> <N/m>}";
      if (!in || !(o.mass_kg > 0) || !(o.mu_static > 0) || !(o.mu_kinetic > 0) || !(o.drop_slip_m > 0) || n < 0 ||
          n > synhand::plant::kMaxContacts)
        return reply(usage);
      synhand::plant::ContactConfig cc[synhand::plant::kMaxContacts];
      for (int i = 0; i < n; ++i) {
        std::string role;
        int ch = -1;
        double angle = 0, lever = 0, k = 0;
        in >> role >> ch >> angle >> lever >> k;
        const int pb = role == "fingers" ? synhand::plant::BOARD_FINGERS : role == "thumb" ? synhand::plant::BOARD_THUMB : -1;
        if (!in || pb < 0 || ch < 0 || ch >= synhand::plant::kDcChannels || !(lever > 0) || !(k > 0)) return reply(usage);
        cc[i].active = true;
        cc[i].board = static_cast<uint8_t>(pb);
        cc[i].channel = static_cast<uint8_t>(ch);
        cc[i].contact.contact_angle_rad = angle;
        cc[i].contact.lever_m = lever;
        cc[i].contact.stiffness_N_per_m = k;
      }
      world_->set_object(o, cc);
      return reply("ok");
    }
    if (c == "release") {
      world_->release_object_stand();
      return reply("ok");
    }
    if (c == "wrist") {
      int n = 0;
      in >> n;
      if (!in || n < 1 || n > 10000) return reply("err wrist <n> {<x> <y> <z> <axis x> <axis y> <axis z> <angle_rad> <dwell_s>}");
      std::vector<synhand::plant::WristWaypoint> wp(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) {
        double v[8];
        for (double& x : v) in >> x;
        if (!in) return reply("err wrist: waypoint " + std::to_string(i) + " needs 8 numbers");
        wp[i] = synhand::plant::WristWaypoint(synhand::plant::Vec3(v[0], v[1], v[2]), synhand::plant::Vec3(v[3], v[4], v[5]),
                                              v[6], v[7]);
      }
      if (!world_->set_wrist_trajectory(wp.data(), n)) return reply("err the wrist refused the trajectory");
      return reply("ok");
    }
    if (c == "stop-wrist") {
      world_->stop_wrist();
      return reply("ok");
    }
    if (c == "wrist-idle") return reply(world_->wrist_state().idle ? "ok 1" : "ok 0");
    if (c == "object-truth") {
      const synhand::plant::ObjectTruth& t = world_->object_truth();
      char s[512];
      snprintf(s, sizeof s, "ok {\"slipped\": %d, \"first_slip_s\": %.6f, \"dropped\": %d, \"drop_s\": %.6f, "
                            "\"landed\": %d, \"land_s\": %.6f, \"held_s\": %.6f, \"sum_normal_n\": %.6f, "
                            "\"load_n\": %.6f, \"capacity_n\": %.6f}",
               t.slipped ? 1 : 0, t.first_slip_time_s, t.dropped ? 1 : 0, t.drop_time_s, t.landed ? 1 : 0, t.land_time_s,
               t.held_time_s, t.sum_normal_N, t.load_N, t.capacity_N);
      return reply(s);
    }
    if (c == "truth") return reply("ok " + truth_json());
    if (c == "time") {
      char s[64];
      snprintf(s, sizeof s, "ok %.6f", t_ / kFcpu);
      return reply(s);
    }
    if (c == "quit") {
      g_stop = 1;
      return reply("ok");
    }
    reply("err unknown command '" + c + "'");
  }

  std::string truth_json() {
    std::ostringstream s;
    char num[64];
    snprintf(num, sizeof num, "%.6f", t_ / kFcpu);
    s << "{\"t_s\": " << num;
    for (int i = 0; i < 2; ++i) {
      if (!board_[i]) continue;
      const int pb = board_[i]->pins().plant_board;
      s << ", \"" << board_[i]->name() << "\": {";
      const char* sep = "";
      s << "\"joint_rad\": [";
      for (int ch = 0; ch < 4; ++ch, sep = ", ") {
        snprintf(num, sizeof num, "%.6f", world_->joint_angle_rad(pb, ch));
        s << sep << num;
      }
      s << "], \"motor_a\": [";
      sep = "";
      for (int ch = 0; ch < 4; ++ch, sep = ", ") {
        snprintf(num, sizeof num, "%.6f", world_->motor_current_A(pb, ch));
        s << sep << num;
      }
      s << "], \"servo_rad\": [";
      sep = "";
      for (int ch = 0; ch < 4; ++ch, sep = ", ") {
        snprintf(num, sizeof num, "%.6f", world_->servo_angle_rad(pb, ch));
        s << sep << num;
      }
      s << "], \"encoder\": [";
      sep = "";
      for (int ch = 0; ch < 4; ++ch, sep = ", ") s << sep << world_->encoder_count(pb, ch);
      s << "], \"eeprom_writes\": " << board_[i]->eeprom_writes() << "}";
    }
    s << "}";
    return s.str();
  }

  bool write_stats(const std::string& path) {
    const std::string tmp = path + ".tmp";
    FILE* f = fopen(tmp.c_str(), "w");
    if (!f) return false;
    const double wall = mono_s() - wall_stats0_, cpu = cpu_s() - cpu_stats0_;
    const double sim = (t_ - t_stats0_) / kFcpu;
    fprintf(f, "{\"harness\": {\"slice_cycles\": %llu, \"speed_target\": %.3f, \"boards\": %d, \"sim_s\": %.6f, "
               "\"wall_s\": %.6f, \"cpu_s\": %.6f, \"sim_per_wall\": %.4f, \"sim_per_cpu\": %.4f, \"lag_s\": %.6f, "
               "\"connections\": %d}, \"boards\": {",
            (unsigned long long)o_.slice, o_.speed, (board_[0] ? 1 : 0) + (board_[1] ? 1 : 0), sim, wall, cpu,
            wall > 0 ? sim / wall : 0.0, cpu > 0 ? sim / cpu : 0.0, lag_s_, connections_);
    const char* sep = "";
    for (auto& b : board_) {
      if (!b) continue;
      fprintf(f, "%s\"%s\": ", sep, b->name());
      b->write_stats_json(f);
      sep = ", ";
    }
    fprintf(f, "}}\n");
    const bool ok = fclose(f) == 0;
    return ok && rename(tmp.c_str(), path.c_str()) == 0;
  }

  Options o_;
  std::unique_ptr<synhand::plant::World> world_;
  std::unique_ptr<McuBoard> board_[2];
  uint64_t t_ = 0, last_io_ = 0, t_stats0_ = 0;
  double wall0_ = 0, lag_s_ = 0;
  double wall_stats0_ = mono_s(), cpu_stats0_ = cpu_s();
  int connections_ = 0;
  bool stdin_closed_ = false;
  std::string line_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, &o)) return 2;
  if (o.profile.empty() && getenv("SYNHAND_SIMAVR_PROFILE")) o.profile = getenv("SYNHAND_SIMAVR_PROFILE");
  if (o.profile_span.empty() && getenv("SYNHAND_SIMAVR_PROFILE_SPAN")) o.profile_span = getenv("SYNHAND_SIMAVR_PROFILE_SPAN");
  if (!o.profile_span.empty() && synhand::simavr::MarkerStats::span_by_name(o.profile_span) < 0) {
    fprintf(stderr, "synhand-simavr: --profile-span: unknown span '%s' (tick, joint, telemetry, command, poll)\n", o.profile_span.c_str());
    return 2;
  }
  Harness h(o);
  if (!h.start()) return 1;
  // Installed after simavr is set up, which installs handlers of its own for some of these.
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGUSR1, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return h.run();
}
