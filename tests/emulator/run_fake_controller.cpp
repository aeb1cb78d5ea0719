// SPDX-License-Identifier: MIT
// A stand-in for hal-firmware in `--sync external` mode, for the `halemu run` tests only: it
// takes the same arguments (--can IFACE --config FILE --sync external|internal
// [--frame-format fd|classic]), checks every frame
// it hears strictly with the codec (identifier, DLC, E2E, ranges, alive counters; any
// failure: a message on stderr and exit 1), answers each SYNC with zero-torque, disabled
// TORQUE_CMD_L / TORQUE_CMD_R, sends telemetry every 20 periods (phase 0, the joint angles
// decoded from the pots with the nominal calibration, the COP from the FRF pads) and a
// heartbeat every 100. Exit codes as the firmware's: 0 on SIGTERM/SIGINT, 1 after losing the
// emulator (no SYNC for 100 ms), 2 on bad arguments. Misbehaviour on demand, by environment:
//   HALEMU_FAKE_STOP_AFTER=N    stop answering after N SYNCs (hangs: keeps running, silent)
//   HALEMU_FAKE_EXIT_AFTER=N    exit 1 after N SYNCs ("safe-state exit")
//   HALEMU_FAKE_CORRUPT_EVERY=N every N-th TORQUE_CMD_L goes out with a broken CRC
//   HALEMU_FAKE_FORCE_FD=1      FD frames even with --frame-format classic
//   HALEMU_FAKE_NO_BOOT=1       no boot-up heartbeat: silent until the first SYNC (as
//                               hal-firmware, whose timers start with the first period)
//   HALEMU_FAKE_LOSS_MS=N       emulator loss after N ms without SYNC (default 100; longer
//                               under user-mode Linux, whose syscalls are ~20x slower)
//   HALEMU_FAKE_KNEE_NM=N       both knee units enabled with N N m (extension: negative)
//   HALEMU_FAKE_KILL_AFTER=N    SIGKILL itself after N SYNCs (a crash: no last words)
//   HALEMU_FAKE_RESUME_AFTER_BUS_LOSS=1  a bus error (send or receive), a rejected frame or an
//                               incomplete period is shrugged off: it carries on and answers
//                               again once the bus is back (what a controller must not do:
//                               tests/emulator/run_bus_down_test.sh)
//   HALEMU_FAKE_BOOT_DELAY_MS=N N ms before it opens the bus (a slow boot: halemu is still
//                               waiting for it; SIGTERM / SIGINT meanwhile: exit 0)
// It links only the bridge (protocol codec + transport), never the firmware core.
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "halemu/bridge/port.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/bridge/protocol_frame.hpp"

namespace br = halemu::bridge;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

long EnvNumber(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atol(v) : 0;
}

uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

[[noreturn]] void Die(const std::string& why) {
  std::fprintf(stderr, "fake controller: %s\n", why.c_str());
  std::exit(1);
}

struct Fake {
  long knee_Nm = 0;  // HALEMU_FAKE_KNEE_NM
  std::unique_ptr<br::Port> port;
  br::BusProfile profile;
  bool resume_after_bus_loss = false;  // HALEMU_FAKE_RESUME_AFTER_BUS_LOSS
  br::CounterTracker sync_tracker{1, 0, false};
  br::CounterTracker pu_trackers[6]{};
  br::CounterTracker shoe_trackers[2]{};
  br::CounterTracker accel_tracker{};
  br::CounterTracker estop_tracker{};
  br::CounterTracker hb_trackers[11]{};
  uint16_t pot[6] = {2048, 2048, 2048, 2048, 2048, 2048};
  float frf[2][3] = {};
  float accel[3] = {0.0F, 0.0F, 9.81F};
  uint8_t cmd_alive[2] = {0, 0};
  uint8_t hb_alive = 0;
  int measurements = 0;

  void Send(const br::Payload& p) {
    if (port->Send(br::ToFrame(p, profile)) != br::PortStatus::kOk) {
      if (!resume_after_bus_loss) Die("cannot send: " + port->LastError());
      std::fprintf(stderr, "fake controller: cannot send: %s (carrying on)\n",
                   port->LastError().c_str());
      // (the loss may be seen here first: then the receive sees no error)
      ForgetCounters();
    }
  }
  // after a bus loss: every counter starts again (the frames in between are gone)
  void ForgetCounters() {
    sync_tracker = br::CounterTracker{1, 0, false};
    for (auto& t : pu_trackers) t = br::CounterTracker{};
    for (auto& t : shoe_trackers) t = br::CounterTracker{};
    accel_tracker = br::CounterTracker{};
    estop_tracker = br::CounterTracker{};
    for (auto& t : hb_trackers) t = br::CounterTracker{};
  }
  void Check(br::DecodeStatus st, const br::Frame& f) {
    if (st != br::DecodeStatus::kOk) {
      char id[16];
      std::snprintf(id, sizeof id, "0x%03x", f.id);
      // carrying on through a bus loss, the frames around it are no reason to stop either
      if (resume_after_bus_loss) {
        std::fprintf(stderr, "fake controller: frame %s: %s (carrying on)\n", id,
                     br::ToString(st));
        return;
      }
      Die(std::string("rejected frame ") + id + ": " + br::ToString(st));
    }
  }
  // decodes one device frame strictly; true if it is a measurement frame of a period
  bool Hear(const br::Frame& f) {
    if (!br::IsProtocolCandidate(f)) Die("unexpected non-data frame");
    if (f.id >= br::kPowerUnitStatusBaseId && f.id < br::kPowerUnitStatusBaseId + 6) {
      br::PowerUnitStatus s;
      int index = 0;
      const int i = static_cast<int>(f.id - br::kPowerUnitStatusBaseId);
      Check(br::UnpackPowerUnitStatus(f.id, f.data, f.len, &s, &index, &pu_trackers[i]), f);
      pot[index] = s.pot_counts;
      return true;
    }
    if (f.id == br::ShoeFrfId(0) || f.id == br::ShoeFrfId(1)) {
      br::ShoeFrf s;
      int side = 0;
      const int i = static_cast<int>(f.id - br::kShoeFrfBaseId);
      Check(br::UnpackShoeFrf(f.id, f.data, f.len, &s, &side, &shoe_trackers[i]), f);
      for (int p = 0; p < 3; ++p) frf[side][p] = s.frf_N[p];
      return true;
    }
    if (f.id == br::kAccelerometerId) {
      br::Accelerometer a;
      Check(br::UnpackAccelerometer(f.id, f.data, f.len, &a, &accel_tracker), f);
      for (int i = 0; i < 3; ++i) accel[i] = a.specific_force_mps2[i];
      return true;
    }
    if (f.id == br::kEstopId) {
      br::EstopStatus e;
      Check(br::UnpackEstop(f.id, f.data, f.len, &e, &estop_tracker), f);
      return false;
    }
    if (f.id > br::kHeartbeatBaseId && f.id <= br::kHeartbeatBaseId + 10) {
      br::Heartbeat h;
      br::Node node{};
      Check(br::UnpackHeartbeat(f.id, f.data, f.len, &h, &node,
                                &hb_trackers[f.id - br::kHeartbeatBaseId]),
            f);
      if (h.state != br::NodeState::kOperational) Die("a device node is not operational");
      return false;
    }
    char id[16];
    std::snprintf(id, sizeof id, "0x%03x", f.id);
    Die(std::string("a frame no device sends: ") + id);
  }
  void Heartbeat(br::NodeState state) {
    br::Heartbeat h;
    h.state = state;
    h.alive_counter = hb_alive;
    hb_alive = static_cast<uint8_t>((hb_alive + 1) & 0xF);
    br::Payload p;
    (void)br::PackHeartbeat(br::Node::kController, h, &p);
    Send(p);
  }
  void Telemetry() {
    // angles from the pots, nominal calibration; COP from the pads (toe, ball, heel)
    static const float kPadX[3] = {0.18F, 0.13F, -0.05F};
    float sum = 0.0F, moment = 0.0F;
    for (int s = 0; s < 2; ++s) {
      for (int p = 0; p < 3; ++p) {
        sum += frf[s][p];
        moment += frf[s][p] * kPadX[p];
      }
    }
    br::TelemetryState st;
    st.phase = 0;
    st.cop_x_m = sum > 30.0F ? moment / sum : 0.0F;
    st.cop_pct = (st.cop_x_m - kPadX[2]) / (kPadX[0] - kPadX[2]) * 100.0F;
    br::TelemetryJointsLeft l;
    br::TelemetryJointsRight r;
    for (int j = 0; j < 3; ++j) {
      l.joint_angle_rad[j] = (static_cast<float>(pot[j]) - 2048.0F) * 1.4490e-3F;
      r.joint_angle_rad[j] = (static_cast<float>(pot[3 + j]) - 2048.0F) * 1.4490e-3F;
    }
    l.trunk_angle_rad = std::atan2(-accel[0], accel[2]);
    br::Payload p;
    (void)br::PackTelemetryState(st, &p);
    Send(p);
    (void)br::PackTelemetryJointsLeft(l, &p);
    Send(p);
    (void)br::PackTelemetryJointsRight(r, &p);
    Send(p);
  }
  void Commands(bool corrupt_left) {
    for (int side = 0; side < 2; ++side) {
      br::TorqueCommand c;
      if (knee_Nm != 0) {
        c.torque_Nm[1] = static_cast<float>(knee_Nm);
        c.enable[1] = true;
      }
      c.alive_counter = cmd_alive[side];
      cmd_alive[side] = static_cast<uint8_t>((cmd_alive[side] + 1) & 0xF);
      br::Payload p;
      (void)br::PackTorqueCommand(side, c, &p);
      if (side == 0 && corrupt_left) p.data[0] ^= 0x01;
      Send(p);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string can, config, sync, frame_format = "fd";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--can") {
      can = argv[i + 1];
    } else if (key == "--config") {
      config = argv[i + 1];
    } else if (key == "--sync") {
      sync = argv[i + 1];
    } else if (key == "--frame-format") {
      frame_format = argv[i + 1];
    } else if (key == "--sync-timeout-ms" || key == "--watchdog-ms") {
      // the wall-clock monitors halemu sets for lockstep: this controller has none
    } else {
      std::fprintf(stderr, "fake controller: unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  if (can.empty() || config.empty() || (sync != "external" && sync != "internal")) {
    std::fprintf(stderr,
                 "fake controller: usage: --can IFACE --config FILE --sync external|internal\n");
    return 2;
  }
  if (access(config.c_str(), R_OK) != 0) {
    std::fprintf(stderr, "fake controller: cannot read config %s\n", config.c_str());
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  const long stop_after = EnvNumber("HALEMU_FAKE_STOP_AFTER");
  const long exit_after = EnvNumber("HALEMU_FAKE_EXIT_AFTER");
  const long corrupt_every = EnvNumber("HALEMU_FAKE_CORRUPT_EVERY");
  const uint64_t loss_ms = EnvNumber("HALEMU_FAKE_LOSS_MS") > 0
                               ? static_cast<uint64_t>(EnvNumber("HALEMU_FAKE_LOSS_MS"))
                               : 100;

  const long kill_after = EnvNumber("HALEMU_FAKE_KILL_AFTER");
  Fake fake;
  fake.knee_Nm = EnvNumber("HALEMU_FAKE_KNEE_NM");
  fake.resume_after_bus_loss = EnvNumber("HALEMU_FAKE_RESUME_AFTER_BUS_LOSS") != 0;
  fake.profile = br::DefaultBusProfile();
  fake.profile.fd = frame_format != "classic" || EnvNumber("HALEMU_FAKE_FORCE_FD") != 0;
  // a slow boot, cut short by a stop request
  const uint64_t boot_end_ns =
      NowNs() + static_cast<uint64_t>(EnvNumber("HALEMU_FAKE_BOOT_DELAY_MS")) * 1000000ULL;
  while (NowNs() < boot_end_ns && !g_stop.load()) {
    const timespec slice{0, 10000000L};
    nanosleep(&slice, nullptr);
  }
  if (g_stop.load()) return 0;
  br::OpenResult r = br::OpenPort(can);
  if (!r.port) {
    std::fprintf(stderr, "fake controller: %s\n", r.error.c_str());
    return 3;
  }
  fake.port = std::move(r.port);
  if (EnvNumber("HALEMU_FAKE_NO_BOOT") == 0) fake.Heartbeat(br::NodeState::kBoot);  // ready

  long syncs = 0;
  long left_commands = 0;
  uint64_t last_sync_ns = 0;
  // --sync internal: its own 1 kHz timer sends SYNC; it takes what arrives within 600 us
  if (sync == "internal") {
    uint64_t next = NowNs() + 1000000ULL;
    while (!g_stop.load()) {
      timespec ts{static_cast<time_t>(next / 1000000000ULL),
                  static_cast<long>(next % 1000000000ULL)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      br::Sync s;
      s.counter = static_cast<uint8_t>(syncs);
      br::Payload p;
      (void)br::PackSync(s, &p);
      fake.Send(p);
      const uint64_t deadline = next + 600000ULL;
      while (NowNs() < deadline && !g_stop.load()) {
        br::Frame m;
        if (fake.port->Receive(&m, 100) == br::PortStatus::kOk) (void)fake.Hear(m);
      }
      ++syncs;
      fake.Commands(false);
      next += 1000000ULL;
      if (NowNs() > next) next = NowNs();  // overrun: no catch-up burst
    }
    std::fprintf(stderr, "fake controller: stopped after %ld SYNCs\n", syncs);
    return 0;
  }
  while (!g_stop.load()) {
    br::Frame f;
    const br::PortStatus st = fake.port->Receive(&f, 20000);
    if (st == br::PortStatus::kTimeout) {
      // a stopped (hung) controller does not notice anything
      const bool hung = stop_after > 0 && syncs > stop_after;
      if (!hung && last_sync_ns != 0 && NowNs() - last_sync_ns > loss_ms * 1000000ULL) {
        Die("emulator lost (no SYNC for " + std::to_string(loss_ms) + " ms)");
      }
      continue;
    }
    if (st != br::PortStatus::kOk) {
      if (g_stop.load()) break;
      std::fprintf(stderr, "fake controller: bus: %s: %s%s\n", br::ToString(st),
                   fake.port->LastError().c_str(),
                   fake.resume_after_bus_loss ? " (carrying on)" : "");
      if (!fake.resume_after_bus_loss) return 3;
      fake.ForgetCounters();
      last_sync_ns = 0;
      continue;
    }
    if (f.id != br::kSyncId) {
      (void)fake.Hear(f);
      continue;
    }
    // a period: SYNC, then its measurement frames (or a 500 ms deadline)
    br::Sync s;
    fake.Check(br::UnpackSync(f.id, f.data, f.len, &s, &fake.sync_tracker), f);
    last_sync_ns = NowNs();
    const int expected = 6 + ((s.counter & 1U) == 0 ? 3 : 0);
    int got = 0;
    // generous: a checker, not a timer
    const uint64_t deadline = NowNs() + 500000000ULL;
    bool lost = false;  // the bus failed in the period (HALEMU_FAKE_RESUME_AFTER_BUS_LOSS)
    while (got < expected && NowNs() < deadline && !g_stop.load()) {
      br::Frame m;
      const br::PortStatus mst = fake.port->Receive(&m, 1000);
      if (mst != br::PortStatus::kOk) {
        if (fake.resume_after_bus_loss && mst != br::PortStatus::kTimeout) {
          lost = true;
          break;
        }
        continue;
      }
      if (m.id == br::kSyncId) Die("SYNC before the period's measurements were complete");
      if (fake.Hear(m)) ++got;
    }
    // (carrying on: the period is abandoned, every counter starts again)
    if (lost) {
      std::fprintf(stderr, "fake controller: bus: %s (carrying on)\n",
                   fake.port->LastError().c_str());
      fake.ForgetCounters();
      last_sync_ns = 0;
      continue;
    }
    // every expected frame, from the first SYNC on (halemu's power-on period gives every
    // node a sample before it)
    if (got < expected && !fake.resume_after_bus_loss) {
      Die("period " + std::to_string(syncs) + ": " + std::to_string(got) + " of " +
          std::to_string(expected) + " measurement frames");
    }
    ++syncs;
    if (kill_after > 0 && syncs >= kill_after) raise(SIGKILL);
    if (exit_after > 0 && syncs >= exit_after)
      Die("safe-state exit after " + std::to_string(syncs) + " SYNCs");
    if (stop_after > 0 && syncs > stop_after) continue;
    // telemetry before the commands; heartbeat every 100 periods
    if ((syncs - 1) % 20 == 0) fake.Telemetry();
    if ((syncs - 1) % 100 == 50) fake.Heartbeat(br::NodeState::kOperational);
    ++left_commands;
    fake.Commands(corrupt_every > 0 && left_commands % corrupt_every == 0);
  }
  std::fprintf(stderr, "fake controller: stopped after %ld SYNCs\n", syncs);
  return 0;
}
