// SPDX-License-Identifier: MIT
// The real hal-firmware binary on a userspace bus, against a scripted fake suit in the test
// (SYNC + measurement frames of a seated patient, ideal power units that echo their
// command): torque commands every period with the right counters and E2E, telemetry and
// heartbeat at their rates, exit 1 with a reason when the SYNC producer falls silent, exit 0
// after disable commands on SIGTERM, exit 2 on a bad parameter file, exit 3 when the bus goes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/port.hpp"
#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/bridge/userspace_bus.hpp"
#include "halemu/fw/params.hpp"

namespace halemu::fw {
namespace {

namespace br = halemu::bridge;

// a temporary folder for the bus socket, config and stderr
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/hal-fw-test-XXXXXX";
    const char* p = mkdtemp(tmpl);
    path_ = p != nullptr ? p : "/tmp";
  }
  ~TempDir() { (void)!std::system(("rm -rf '" + path_ + "'").c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// hal-firmware as a child process, stderr to a file
class FirmwareProcess {
 public:
  FirmwareProcess(const std::vector<std::string>& args, const std::string& stderr_path)
      : stderr_path_(stderr_path) {
    pid_ = fork();
    if (pid_ == 0) {
      FILE* err = std::freopen(stderr_path.c_str(), "w", stderr);
      (void)err;
      std::vector<char*> argv;
      std::string bin = HALEMU_FIRMWARE_BINARY;
      argv.push_back(bin.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
  }
  ~FirmwareProcess() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  // waits (bounded, so a broken binary fails the test instead of hanging it) for the exit
  // code; -1 if it did not exit
  int Wait(int max_ms = 10000) {
    for (int i = 0; i < max_ms / 5; ++i) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }
  void Signal(int sig) { kill(pid_, sig); }
  std::string Stderr() const { return ReadFile(stderr_path_); }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  std::string stderr_path_;
};

// pot counts of an angle with the default calibration (theta = (counts - 2048) * scale)
uint16_t Counts(float angle_rad) {
  const Params p = DefaultParams();
  return static_cast<uint16_t>(
      std::lround(p.pot_offset_counts[0] + angle_rad / p.pot_scale_rad_per_count[0]));
}

// the emulator's side, scripted: a seated patient and ideal power units
class FakeSuit {
 public:
  explicit FakeSuit(br::Port* port) : port_(port) {
    rx_[0].max_step = 1;  // every period's command must arrive: no loss tolerated
    rx_[1].max_step = 1;
  }

  // SYNC n and the measurements of period n (docs/protocol.md): power units every period,
  // shoes and accelerometer on even n, the e-stop panel every 10th period (10 ms)
  void SendPeriod(uint8_t n, bool send_sync = true) {
    std::vector<br::Frame> frames;
    br::Payload p;
    if (send_sync) {
      br::Sync sync;
      sync.counter = n;
      EXPECT_EQ(br::PackSync(sync, &p), br::PackStatus::kOk);
      frames.push_back(Frame(p));
    }
    for (int j = 0; j < kNumJoints; ++j) {
      if (j != silent_unit_) frames.push_back(Frame(PowerUnit(j)));
    }
    if (n % 2 == 0) {
      for (int s = 0; s < kNumSides; ++s) {
        br::ShoeFrf shoe;
        shoe.frf_N[kToe] = 10.0F;
        shoe.frf_N[kBall] = 40.0F;
        shoe.frf_N[kHeel] = 40.0F;
        shoe.airbag_kg = 9.2F;
        shoe.alive_counter = Next(&shoe_counter_[s]);
        EXPECT_EQ(br::PackShoeFrf(s, shoe, &p), br::PackStatus::kOk);
        frames.push_back(Frame(p));
      }
      br::Accelerometer acc;
      acc.alive_counter = Next(&accel_counter_);
      EXPECT_EQ(br::PackAccelerometer(acc, &p), br::PackStatus::kOk);
      frames.push_back(Frame(p));
    }
    if (periods_ % 10 == 0) {
      br::EstopStatus e;
      e.alive_counter = Next(&estop_counter_);
      EXPECT_EQ(br::PackEstop(e, &p), br::PackStatus::kOk);
      frames.push_back(Frame(p));
    }
    ++periods_;
    if (jitter_max_us_ == 0) {
      size_t sent = 0;
      ASSERT_EQ(port_->SendBatch(frames.data(), frames.size(), &sent), br::PortStatus::kOk);
      return;
    }
    // one by one with random wall-clock gaps (shorter than the collection deadline)
    for (const br::Frame& f : frames) {
      std::this_thread::sleep_for(std::chrono::microseconds(rng_() % jitter_max_us_));
      ASSERT_EQ(port_->Send(f), br::PortStatus::kOk);
    }
  }

  /// Sends the frames of a period one by one with random gaps up to max_us (0: one batch).
  void Jitter(uint32_t max_us, uint32_t seed) {
    jitter_max_us_ = max_us;
    rng_.seed(seed);
  }
  /// Every torque command received, as raw bytes, in order.
  const std::vector<std::array<uint8_t, 8>>& CommandBytes() const { return command_bytes_; }

  // receives until both torque commands of the period are in; false on timeout. Every
  // command must pass E2E and advance its alive counter by exactly one.
  bool AwaitCommands(int64_t timeout_us = 5000000) {
    bool got[2] = {false, false};
    while (!got[0] || !got[1]) {
      br::Frame f;
      const br::PortStatus st = port_->Receive(&f, timeout_us);
      if (st != br::PortStatus::kOk) return false;
      if (f.id == br::TorqueCommandId(0) || f.id == br::TorqueCommandId(1)) {
        const int side = f.id == br::TorqueCommandId(0) ? 0 : 1;
        br::TorqueCommand cmd;
        int s = -1;
        const br::DecodeStatus ds =
            br::UnpackTorqueCommand(f.id, f.data, f.len, &cmd, &s, &rx_[side]);
        EXPECT_EQ(ds, br::DecodeStatus::kOk) << "command " << commands_ << ": " << br::ToString(ds);
        EXPECT_FALSE(got[side]) << "two commands for one leg in one period";
        got[side] = true;
        std::array<uint8_t, 8> bytes{};
        std::copy(f.data, f.data + 8, bytes.begin());
        command_bytes_.push_back(bytes);
        last_cmd_[side] = cmd;
        ++commands_;
      } else {
        Other(f);
      }
    }
    return true;
  }

  // drains what arrives within timeout_us
  void Drain(int64_t timeout_us) {
    br::Frame f;
    while (port_->Receive(&f, timeout_us) == br::PortStatus::kOk) {
      if (f.id == br::TorqueCommandId(0) || f.id == br::TorqueCommandId(1)) {
        const int side = f.id == br::TorqueCommandId(0) ? 0 : 1;
        br::TorqueCommand cmd;
        int s = -1;
        EXPECT_EQ(br::UnpackTorqueCommand(f.id, f.data, f.len, &cmd, &s, &rx_[side]),
                  br::DecodeStatus::kOk);
        last_cmd_[side] = cmd;
        ++commands_;
        ++late_commands_;
      } else {
        Other(f);
      }
    }
  }

  /// Power unit `index` stops sending (-1: none).
  void SilenceUnit(int index) { silent_unit_ = index; }
  const br::TorqueCommand& LastCommand(int side) const { return last_cmd_[side]; }
  int Commands() const { return commands_; }
  int LateCommands() const { return late_commands_; }
  int TelemetryFrames() const { return telemetry_; }
  int Heartbeats() const { return heartbeats_; }
  uint32_t LastTelemetryFaults() const { return telemetry_faults_; }
  bool HeardEmergency() const { return emergencies_ > 0; }
  uint32_t LastEmergencyFaults() const { return emergency_faults_; }
  br::NodeState LastHeartbeat() const { return heartbeat_state_; }
  br::NodeState FirstHeartbeat() const { return first_heartbeat_; }
  int Syncs() const { return syncs_; }
  uint8_t LastSync() const { return last_sync_; }

  // internal mode: waits for the firmware's SYNC; false on timeout
  bool AwaitSync(uint8_t* counter, int64_t timeout_us = 5000000) {
    const int before = syncs_;
    while (syncs_ == before) {
      br::Frame f;
      if (port_->Receive(&f, timeout_us) != br::PortStatus::kOk) return false;
      Other(f);
    }
    *counter = last_sync_;
    return true;
  }

 private:
  static uint8_t Next(uint8_t* c) {
    const uint8_t v = *c;
    *c = static_cast<uint8_t>((v + 1U) & 0xFU);
    return v;
  }
  br::Frame Frame(const br::Payload& p) { return br::ToFrame(p, br::DefaultBusProfile()); }

  // a seated wearer: hip and knee 90 deg, ankle 0; the unit echoes its last command
  br::Payload PowerUnit(int j) {
    static constexpr float kTorquePerCurrent[3] = {7.0F, 6.0F, 4.0F};
    const int side = j / kJointsPerLeg;
    const int joint = j % kJointsPerLeg;
    br::PowerUnitStatus s;
    // the knees move a little (a few degrees, inside the seated window) so the commands vary
    const float wobble_rad =
        joint == kKnee ? 0.05F * std::sin(0.01F * static_cast<float>(periods_)) : 0.0F;
    s.pot_counts = Counts(joint == kAnkle ? 0.0F : 1.5708F + wobble_rad);
    s.enabled = last_cmd_[side].enable[joint];
    s.current_A = s.enabled ? last_cmd_[side].torque_Nm[joint] / kTorquePerCurrent[joint] : 0.0F;
    s.torque_estimate_Nm = s.enabled ? last_cmd_[side].torque_Nm[joint] : 0.0F;
    s.alive_counter = Next(&pu_counter_[j]);
    br::Payload p;
    EXPECT_EQ(br::PackPowerUnitStatus(j, s, &p), br::PackStatus::kOk);
    return p;
  }

  void Other(const br::Frame& f) {
    if (f.id == br::kTelemetryStateId) {
      br::TelemetryState st;
      EXPECT_EQ(br::UnpackTelemetryState(f.id, f.data, f.len, &st), br::DecodeStatus::kOk);
      telemetry_faults_ = st.fault_bits;
      ++telemetry_;
    } else if (f.id == br::HeartbeatId(br::Node::kController)) {
      br::Heartbeat hb;
      br::Node node{};
      EXPECT_EQ(br::UnpackHeartbeat(f.id, f.data, f.len, &hb, &node, &hb_rx_),
                br::DecodeStatus::kOk);
      heartbeat_state_ = hb.state;
      if (heartbeats_ == 0) first_heartbeat_ = hb.state;
      ++heartbeats_;
    } else if (f.id == br::kControllerEmergencyId) {
      br::ControllerEmergency e;
      EXPECT_EQ(br::UnpackControllerEmergency(f.id, f.data, f.len, &e), br::DecodeStatus::kOk);
      emergency_faults_ = e.fault_bits;
      ++emergencies_;
    } else if (f.id == br::kSyncId) {
      br::Sync s;
      EXPECT_EQ(br::UnpackSync(f.id, f.data, f.len, &s, &sync_rx_), br::DecodeStatus::kOk);
      last_sync_ = s.counter;
      ++syncs_;
    }
  }

  br::Port* port_;
  br::CounterTracker rx_[2];
  br::CounterTracker hb_rx_;
  br::CounterTracker sync_rx_;
  br::TorqueCommand last_cmd_[2];
  uint8_t pu_counter_[kNumJoints] = {};
  uint8_t shoe_counter_[kNumSides] = {};
  uint8_t accel_counter_ = 0;
  uint8_t estop_counter_ = 0;
  int periods_ = 0;
  int silent_unit_ = -1;
  uint32_t jitter_max_us_ = 0;
  std::mt19937 rng_;
  std::vector<std::array<uint8_t, 8>> command_bytes_;
  int commands_ = 0;
  int late_commands_ = 0;
  int telemetry_ = 0;
  int heartbeats_ = 0;
  int emergencies_ = 0;
  int syncs_ = 0;
  uint8_t last_sync_ = 0;
  uint32_t telemetry_faults_ = 0xFFFFFFFF;
  uint32_t emergency_faults_ = 0;
  br::NodeState heartbeat_state_ = br::NodeState::kBoot;
  br::NodeState first_heartbeat_ = br::NodeState::kOperational;
};

// GIVEN a bus (a userspace hub, or SocketCAN vcan0 when HALEMU_SOCKETCAN is set: ctest
// fw_app.process_socketcan runs this binary through tools/with-vcan), our port on it, and
// hal-firmware started on it
class ProcessTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "socketcan") {
      const char* mode = std::getenv("HALEMU_SOCKETCAN");
      if (mode == nullptr) GTEST_SKIP() << "runs in ctest fw_app.process_socketcan (vcan0)";
      if (!br::SocketCanInterfaceExists("vcan0")) {
        if (std::string(mode) == "require") FAIL() << "HALEMU_SOCKETCAN=require but no vcan0";
        GTEST_SKIP() << "no vcan0";
      }
      iface_ = "socketcan:vcan0";
    } else {
      const std::string socket = dir_.path() + "/bus.sock";
      hub_ = std::make_unique<br::UserspaceBusHub>(socket);
      std::string error;
      ASSERT_TRUE(hub_->Start(&error)) << error;
      iface_ = "userspace:" + socket;
    }
    br::OpenResult r = br::OpenPort(iface_);
    ASSERT_TRUE(r.port) << r.error;
    port_ = std::move(r.port);
  }

  void Start(std::vector<std::string> extra) {
    std::vector<std::string> args = {"--can", iface_};
    args.insert(args.end(), extra.begin(), extra.end());
    fw_ = std::make_unique<FirmwareProcess>(
        args, dir_.path() + "/stderr" + std::to_string(++starts_) + ".txt");
    // lockstep starts once the firmware is on the bus (frames before would be lost): its
    // startup line is written after its port is open; the hub also counts its members
    for (int i = 0; i < 2000 && fw_->Stderr().find("hal-firmware: can ") == std::string::npos;
         ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_NE(fw_->Stderr().find("hal-firmware: can "), std::string::npos)
        << "no startup line: " << fw_->Stderr();
    for (int i = 0; hub_ && i < 1000 && hub_->Stats().members < 2; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (hub_) {
      ASSERT_EQ(hub_->Stats().members, 2) << "not on the bus: " << fw_->Stderr();
    }
  }

  TempDir dir_;
  std::string iface_;
  std::unique_ptr<br::UserspaceBusHub> hub_;
  std::unique_ptr<br::Port> port_;
  std::unique_ptr<FirmwareProcess> fw_;
  int starts_ = 0;
};

INSTANTIATE_TEST_SUITE_P(Transports, ProcessTest, ::testing::Values("userspace", "socketcan"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST_P(ProcessTest, LockstepCommandsEveryPeriodThenSigtermDisablesAndExitsZero) {
  ASSERT_NO_FATAL_FAILURE(Start({"--sync", "external", "--sync-timeout-ms", "2000"}));
  FakeSuit suit(port_.get());
  // 300 periods of a seated patient: each SYNC answered by both commands before the next
  constexpr int kPeriods = 300;
  for (int n = 0; n < kPeriods; ++n) {
    suit.SendPeriod(static_cast<uint8_t>(n));
    ASSERT_TRUE(suit.AwaitCommands()) << "no commands for period " << n << "\n" << fw_->Stderr();
  }
  EXPECT_EQ(suit.Commands(), 2 * kPeriods);
  // telemetry every 20 ms (20 periods), heartbeat every 100 ms, from the first period on; they
  // follow the commands of their period, so the last may still be in flight
  suit.Drain(100000);
  EXPECT_EQ(suit.TelemetryFrames(), kPeriods / 20);  // TELEMETRY_STATE frames
  EXPECT_EQ(suit.Heartbeats(), 1 + kPeriods / 100);  // the boot-up one first
  EXPECT_EQ(suit.FirstHeartbeat(), br::NodeState::kBoot);
  EXPECT_EQ(suit.LateCommands(), 0);
  // a seated patient with consistent sensors: no fault
  EXPECT_EQ(suit.LastTelemetryFaults(), 0U) << fw_->Stderr();
  EXPECT_FALSE(suit.HeardEmergency());
  EXPECT_EQ(suit.LastHeartbeat(), br::NodeState::kOperational);

  // WHEN SIGTERM: disable commands, heartbeat STOPPED, exit 0
  fw_->Signal(SIGTERM);
  const int rc = fw_->Wait();
  suit.Drain(200000);
  EXPECT_EQ(rc, 0) << fw_->Stderr();
  EXPECT_EQ(suit.Commands(), 2 * kPeriods + 2);
  for (int side = 0; side < kNumSides; ++side) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      EXPECT_FALSE(suit.LastCommand(side).enable[j]);
      EXPECT_EQ(suit.LastCommand(side).torque_Nm[j], 0.0F);
    }
  }
  EXPECT_EQ(suit.LastHeartbeat(), br::NodeState::kStopped);
  const std::string err = fw_->Stderr();
  EXPECT_NE(err.find("sync external"), std::string::npos) << err;
  EXPECT_NE(err.find(iface_), std::string::npos) << err;
  EXPECT_NE(err.find("stop requested"), std::string::npos) << err;
}

TEST_P(ProcessTest, LockstepCommandsDoNotDependOnWallClockTiming) {
  // the same scripted run twice: once in one batch per period, once frame by frame with
  // random gaps; time comes from the SYNC count, so the commands must be identical bytes
  std::vector<std::array<uint8_t, 8>> runs[2];
  for (int run = 0; run < 2; ++run) {
    // (a long collection deadline: only a stall of the machine beyond it could change the
    // period a frame lands in)
    ASSERT_NO_FATAL_FAILURE(Start({"--sync-timeout-ms", "2000", "--collect-us", "500000"}));
    FakeSuit suit(port_.get());
    if (run == 1) suit.Jitter(500, 7);
    for (int n = 0; n < 120; ++n) {
      suit.SendPeriod(static_cast<uint8_t>(n));
      ASSERT_TRUE(suit.AwaitCommands()) << fw_->Stderr();
    }
    fw_->Signal(SIGTERM);
    EXPECT_EQ(fw_->Wait(), 0);
    suit.Drain(50000);
    runs[run] = suit.CommandBytes();
    runs[run].resize(240);  // the stop batch is not part of the comparison
    fw_.reset();
  }
  for (size_t i = 0; i < runs[0].size(); ++i) {
    ASSERT_TRUE(runs[0][i] == runs[1][i])
        << "command " << i << " (period " << i / 2 << ") differs\n"
        << ReadFile(dir_.path() + "/stderr2.txt");
  }
  // and the commands did vary (the comparison is not of constants)
  std::vector<std::array<uint8_t, 8>> sorted = runs[0];
  for (auto& b : sorted) b[0] = b[1] = 0;  // ignore CRC and counter
  std::sort(sorted.begin(), sorted.end());
  EXPECT_GT(std::unique(sorted.begin(), sorted.end()) - sorted.begin(), 10);
}

TEST_P(ProcessTest, SilenceOfTheSyncProducerGivesSafeStateAndExitOne) {
  ASSERT_NO_FATAL_FAILURE(Start({"--sync", "external", "--sync-timeout-ms", "100"}));
  FakeSuit suit(port_.get());
  for (int n = 0; n < 50; ++n) {
    suit.SendPeriod(static_cast<uint8_t>(n));
    ASSERT_TRUE(suit.AwaitCommands()) << fw_->Stderr();
  }
  // WHEN the emulator falls silent
  const int rc = fw_->Wait();
  suit.Drain(200000);
  EXPECT_EQ(rc, 1) << fw_->Stderr();
  const std::string err = fw_->Stderr();
  EXPECT_NE(err.find("no SYNC for 100 ms"), std::string::npos) << err;
  // THEN its last period saw every node stale: the core latched the unit timeout and,
  // seated, held him (phase 0's safe state, docs/safety.md: every unit silent at once is the
  // link, so none is switched off; the knees keep cancelling the spring, and the units'
  // own watchdog holds that once the commands stop); the emergency said so
  EXPECT_EQ(suit.LateCommands(), 2);
  EXPECT_TRUE(suit.HeardEmergency());
  EXPECT_NE(suit.LastEmergencyFaults() & kFaultUnitTimeout, 0U);
  EXPECT_NE(err.find("reaction hold"), std::string::npos) << err;
  for (int side = 0; side < kNumSides; ++side) {
    EXPECT_TRUE(suit.LastCommand(side).enable[kKnee]) << side;
  }
}

TEST_P(ProcessTest, SilentPowerUnitIsWaitedForOnceThenTheCoreLatchesItsTimeout) {
  ASSERT_NO_FATAL_FAILURE(Start({"--collect-us", "50000"}));
  FakeSuit suit(port_.get());
  for (int n = 0; n < 20; ++n) {
    suit.SendPeriod(static_cast<uint8_t>(n));
    ASSERT_TRUE(suit.AwaitCommands()) << fw_->Stderr();
  }
  // WHEN the left knee unit falls silent: every period is still answered
  suit.SilenceUnit(1);
  for (int n = 20; n < 60; ++n) {
    suit.SendPeriod(static_cast<uint8_t>(n));
    ASSERT_TRUE(suit.AwaitCommands()) << fw_->Stderr();
  }
  suit.Drain(50000);
  // THEN the core saw it age past unit_timeout_us (5 ms) and latched the fault
  EXPECT_TRUE(suit.HeardEmergency());
  EXPECT_NE(suit.LastEmergencyFaults() & kFaultUnitTimeout, 0U);
  fw_->Signal(SIGTERM);
  EXPECT_EQ(fw_->Wait(), 0);
  const std::string err = fw_->Stderr();
  // waited for once (the deadline), not every period
  EXPECT_NE(err.find("without a frame from: PU_KNEE_L"), std::string::npos) << err;
  EXPECT_NE(err.find("collections ended by deadline 1,"), std::string::npos) << err;
}

TEST_P(ProcessTest, NoSyncAtAllAfterStartIsExitOneWithAReason) {
  ASSERT_NO_FATAL_FAILURE(Start({"--startup-timeout-ms", "200"}));
  EXPECT_EQ(fw_->Wait(), 1);
  EXPECT_NE(fw_->Stderr().find("no SYNC within 200 ms of start"), std::string::npos)
      << fw_->Stderr();
}

TEST_P(ProcessTest, BusGoneIsExitThree) {
  // a SYNC timeout far beyond the time `ip link` takes (fork + exec: > 100 ms in user-mode
  // Linux), so that the bus error, not the SYNC loss, is what the firmware sees first
  ASSERT_NO_FATAL_FAILURE(Start({"--sync-timeout-ms", "5000"}));
  FakeSuit suit(port_.get());
  for (int n = 0; n < 10; ++n) {
    suit.SendPeriod(static_cast<uint8_t>(n));
    ASSERT_TRUE(suit.AwaitCommands()) << fw_->Stderr();
  }
  // the hub stops, or the interface goes down (as root in user-mode Linux)
  if (hub_) {
    hub_->Stop();
  } else if (std::system("ip link set vcan0 down") != 0) {
    GTEST_SKIP() << "cannot take vcan0 down here (not root)";
  }
  const int rc = fw_->Wait();
  // (the interface back up: the firmware has ended and stays ended)
  if (!hub_) {
    EXPECT_EQ(std::system("ip link set vcan0 up"), 0);
  }
  // the bus error it is, named (a downed vcan0: ENETDOWN on the next receive), after one try
  // to disable the units, which a bus that is gone does not take
  EXPECT_EQ(rc, 3) << fw_->Stderr();
  EXPECT_NE(fw_->Stderr().find("bus error: receive failed"), std::string::npos) << fw_->Stderr();
  EXPECT_NE(fw_->Stderr().find(hub_ ? "the bus hub closed the connection" : "Network is down"),
            std::string::npos)
      << fw_->Stderr();
  EXPECT_NE(fw_->Stderr().find("disable commands not sent"), std::string::npos) << fw_->Stderr();
}

TEST_P(ProcessTest, InternalSyncProducesSyncAndCommandsFollowEachPeriod) {
  // 10 ms periods under user-mode Linux (syscalls ~20x slower), with timeouts to match:
  // only the parameter file differs
  std::vector<std::string> args = {"--sync", "internal"};
  std::string period = "2000";
  if (!hub_) {
    period = "10000";
    const std::string cfg = dir_.path() + "/slow.yaml";
    std::ofstream(cfg) << "control_period_us: 10000\nunit_timeout_us: 20000\n"
                          "shoe_timeout_us: 20000\naccel_timeout_us: 20000\n"
                          "deadline_max_us: 15000\n";
    args.insert(args.end(), {"--config", cfg});
  } else {
    args.insert(args.end(), {"--period-us", period});
  }
  ASSERT_NO_FATAL_FAILURE(Start(args));
  FakeSuit suit(port_.get());
  // answer each of our SYNCs with the period's measurements (no SYNC from us)
  for (int k = 0; k < 100; ++k) {
    uint8_t n = 0;
    ASSERT_TRUE(suit.AwaitSync(&n)) << fw_->Stderr();
    EXPECT_EQ(n, static_cast<uint8_t>(k));
    suit.SendPeriod(n, false);
    ASSERT_TRUE(suit.AwaitCommands()) << fw_->Stderr();
  }
  fw_->Signal(SIGINT);
  EXPECT_EQ(fw_->Wait(), 0) << fw_->Stderr();
  EXPECT_NE(fw_->Stderr().find("sync internal, period " + period + " us"), std::string::npos)
      << fw_->Stderr();
}

TEST(Process, BadParameterFileIsExitTwoNamingFileLineAndKey) {
  TempDir dir;
  const std::string cfg = dir.path() + "/fw.yaml";
  std::ofstream(cfg) << "shank_mass_kg: 7\nshank_mas_kg: 7\n";
  FirmwareProcess fw({"--can", "loopback:x", "--config", cfg}, dir.path() + "/err.txt");
  EXPECT_EQ(fw.Wait(), 2);
  EXPECT_NE(fw.Stderr().find(cfg + ":2:1: shank_mas_kg: unknown key"), std::string::npos)
      << fw.Stderr();
  // out of range: the core's validation names field and range
  std::ofstream(cfg) << "torque_limit_Nm: [70, 60, 40, 70, 65, 40]\n";
  FirmwareProcess fw2({"--can", "loopback:x", "--config", cfg}, dir.path() + "/err2.txt");
  EXPECT_EQ(fw2.Wait(), 2);
  EXPECT_NE(fw2.Stderr().find(cfg + ":1:35: torque_limit_Nm[4]: value 65 out of range "
                                    "(allowed [1, 60])"),
            std::string::npos)
      << fw2.Stderr();
}

TEST(Process, BadArgumentsAreExitTwo) {
  TempDir dir;
  FirmwareProcess fw({"--can", "loopback:x", "--sync", "sometimes"}, dir.path() + "/err.txt");
  EXPECT_EQ(fw.Wait(), 2);
  FirmwareProcess fw2({"--sync", "external"}, dir.path() + "/err2.txt");
  EXPECT_EQ(fw2.Wait(), 2);
  EXPECT_NE(fw2.Stderr().find("--can"), std::string::npos) << fw2.Stderr();
}

TEST(Process, AMalformedCanInterfaceIsExitTwoAndAMissingOneExitThree) {
  TempDir dir;
  // the string itself is wrong: usage (2), saying what was expected
  FirmwareProcess fw({"--can", "bogus:xyz"}, dir.path() + "/err.txt");
  EXPECT_EQ(fw.Wait(), 2) << fw.Stderr();
  EXPECT_NE(fw.Stderr().find("expected socketcan:IFACE, userspace:PATH"), std::string::npos)
      << fw.Stderr();
  FirmwareProcess fw2({"--can", "userspace:"}, dir.path() + "/err2.txt");
  EXPECT_EQ(fw2.Wait(), 2) << fw2.Stderr();
  const std::string long_path = "/tmp/" + std::string(120, 'p') + ".sock";
  FirmwareProcess fw3({"--can", "userspace:" + long_path}, dir.path() + "/err3.txt");
  EXPECT_EQ(fw3.Wait(), 2) << fw3.Stderr();
  EXPECT_NE(fw3.Stderr().find("holds at most 107"), std::string::npos) << fw3.Stderr();
  // well formed, but no such interface here: the bus failed (3)
  FirmwareProcess fw4({"--can", "socketcan:halemu-none9"}, dir.path() + "/err4.txt");
  EXPECT_EQ(fw4.Wait(), 3) << fw4.Stderr();
}

TEST(Process, PrintConfigWritesAFileThatLoadsBack) {
  TempDir dir;
  const std::string cfg = dir.path() + "/defaults.yaml";
  const std::string cmd = std::string(HALEMU_FIRMWARE_BINARY) + " --print-config > " + cfg;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_NE(ReadFile(cfg).find("control_period_us: 1000\n"), std::string::npos);
  // the printed file is accepted, and printing it again gives the same text
  const std::string cmd2 =
      std::string(HALEMU_FIRMWARE_BINARY) + " --config " + cfg + " --print-config > " + cfg + ".2";
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  EXPECT_EQ(ReadFile(cfg), ReadFile(cfg + ".2"));
}

}  // namespace
}  // namespace halemu::fw
