// SPDX-License-Identifier: MIT
// Whole `halemu run`s in lockstep over the userspace bus against the stand-in controller
// (run_fake_controller): the outputs' contract, SYNC then commands every period in can.log,
// the bus load against the frames' own bit lengths, byte-for-byte determinism, and the
// failure paths (firmware silent, firmware dies, corrupt commands, bad input, Ctrl-C).
#include <errno.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/frame.hpp"
#include "halemu/bridge/userspace_bus.hpp"
#include "halemu/emu/recorder.hpp"
#include "process.hpp"

namespace halemu::emu {
namespace {

namespace br = halemu::bridge;

constexpr char kShortScenario[] =
    "name: run-test\n"
    "duration_s: 0.4\n"
    "seed: 5\n"
    "start: {posture: seated, settle_s: 0.2}\n"
    "pass: {no_fall: true, joints_within_stops: true, no_other_contact: true}\n";

using test::Exists;
using test::ReadFile;
using test::WriteFile;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) lines.push_back(line);
  return lines;
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream ss(line);
  while (std::getline(ss, field, sep)) fields.push_back(field);
  if (!line.empty() && line.back() == sep) fields.emplace_back();
  return fields;
}

/// Halemu(): SIGINT once the firmware has been started.
constexpr int kInterruptOnFirmwareStart = -1;

/// The firmware's pid from halemu's "halemu: firmware PATH ARGS (pid N)" line; -1 if none.
pid_t FirmwarePid(const std::string& halemu_stdout) {
  const size_t at = halemu_stdout.find("(pid ");
  return at == std::string::npos ? -1
                                 : static_cast<pid_t>(std::atoi(halemu_stdout.c_str() + at + 5));
}

/// True once no process `pid` exists (halemu reaped its child; an orphan's reaping by init may
/// take a moment, so this looks for up to 2 s).
bool ProcessGone(pid_t pid) {
  for (int i = 0; i < 200; ++i) {
    if (kill(pid, 0) != 0 && errno == ESRCH) return true;
    const timespec slice{0, 10000000L};
    nanosleep(&slice, nullptr);
  }
  return false;
}

/// What one halemu invocation did.
struct Invocation {
  int exit_code = -1;
  std::string out, err;
};

/// A fresh folder under /tmp (short: the bus socket lives in it).
class RunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = test::MakeTempDir("halemu-run-test");
    ASSERT_FALSE(root_.empty());
    scenario_ = root_ + "/short.yaml";
    WriteFile(scenario_, kShortScenario);
  }
  void TearDown() override {
    if (!root_.empty() && !HasFailure()) {
      const std::string cmd = "rm -rf '" + root_ + "'";
      (void)std::system(cmd.c_str());
    }
  }

  /// Runs halemu with `args` and extra environment; if interrupt_after_ms > 0, sends it
  /// SIGINT that long after the start; if kInterruptOnFirmwareStart, as soon as its stdout
  /// says the firmware runs ("(pid N)").
  Invocation Halemu(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                    int interrupt_after_ms = 0) {
    std::vector<std::string> argv{HALEMU_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    test::ProcessOptions options;
    options.env = env;
    if (interrupt_after_ms > 0) options.interrupt_after_ms = interrupt_after_ms;
    if (interrupt_after_ms == kInterruptOnFirmwareStart)
      options.interrupt_when_stdout_has = "(pid ";
    const test::ProcessResult r = test::RunProcess(argv, root_, options);
    return Invocation{r.exit_code, r.out, r.err};
  }

  /// halemu run of the short scenario into `out` with the stand-in controller.
  Invocation RunShort(const std::string& out, const std::vector<std::string>& extra = {},
                      const std::vector<std::string>& env = {}, int interrupt_after_ms = 0) {
    std::vector<std::string> args{"run",          scenario_, "--bus",      "userspace",
                                  "--out",        out,       "--firmware", HALEMU_FAKE_CONTROLLER,
                                  "--no-progress"};
    args.insert(args.end(), extra.begin(), extra.end());
    return Halemu(args, env, interrupt_after_ms);
  }

  /// summary.json checked against the contract by a real JSON parser; selected fields.
  std::map<std::string, std::string> Summary(const std::string& dir) {
    std::map<std::string, std::string> fields;
    const std::string cmd = std::string("/usr/bin/python3 ") + HALEMU_RUN_SUMMARY_CHECK + " '" +
                            dir + "/summary.json' > '" + root_ + "/fields.txt' 2>&1";
    const int rc = std::system(cmd.c_str());
    const std::string text = ReadFile(root_ + "/fields.txt");
    EXPECT_EQ(rc, 0) << "summary.json breaks the contract: " << text;
    for (const auto& line : Lines(text)) {
      const size_t eq = line.find('=');
      if (eq != std::string::npos) fields[line.substr(0, eq)] = line.substr(eq + 1);
    }
    return fields;
  }

  /// A run that SIGINT cut short: exit 1, the firmware process gone afterwards, summary.json
  /// valid, failed and marked interrupted. Returns its fields.
  std::map<std::string, std::string> ExpectInterrupted(const Invocation& inv,
                                                       const std::string& out) {
    EXPECT_EQ(inv.exit_code, 1) << inv.err;
    const pid_t fw = FirmwarePid(inv.out);
    EXPECT_GT(fw, 0) << inv.out;
    if (fw > 0) {
      EXPECT_TRUE(ProcessGone(fw)) << "the firmware " << fw << " outlived halemu";
    }
    auto s = Summary(out);
    EXPECT_EQ(s["interrupted"], "true");
    EXPECT_EQ(s["pass"], "false");
    EXPECT_NE(s["failures"].find("interrupted by SIGINT"), std::string::npos) << s["failures"];
    return s;
  }

  std::string root_;
  std::string scenario_;
};

/// One can.log line: simulated time (us) and the frame.
struct LoggedFrame {
  uint64_t t_us = 0;
  br::Frame frame;
};

std::vector<LoggedFrame> ParseCanLog(const std::string& path) {
  std::vector<LoggedFrame> frames;
  for (const auto& line : Lines(ReadFile(path))) {
    LoggedFrame f;
    std::string error;
    // "(sec.usec) IFACE FRAME"
    const auto parts = Split(line, ' ');
    EXPECT_EQ(parts.size(), 3u) << line;
    if (parts.size() != 3) continue;
    EXPECT_TRUE(br::ParseCandump(parts[2], &f.frame, &error)) << line << ": " << error;
    const std::string stamp = parts[0].substr(1, parts[0].size() - 2);
    const size_t dot = stamp.find('.');
    EXPECT_EQ(stamp.size() - dot - 1, 6u) << line;
    f.t_us = std::stoull(stamp.substr(0, dot)) * 1000000ULL + std::stoull(stamp.substr(dot + 1));
    EXPECT_EQ(parts[1], "userspace");
    frames.push_back(f);
  }
  return frames;
}

TEST_F(RunTest, LockstepRunLeavesTheContractedOutputs) {
  const std::string out = root_ + "/out";
  const Invocation inv = RunShort(out);
  ASSERT_EQ(inv.exit_code, 0) << inv.out << inv.err;
  EXPECT_NE(inv.out.find("userspace"), std::string::npos) << "the bus used is said on stdout";

  // summary.json: the contract, a pass, 400 periods of 1 ms, no misses
  auto s = Summary(out);
  EXPECT_EQ(s["pass"], "true");
  EXPECT_EQ(s["interrupted"], "false");
  EXPECT_EQ(s["mode"], "lockstep");
  EXPECT_EQ(s["transport"], "userspace");
  EXPECT_EQ(s["seed"], "5");
  EXPECT_EQ(s["periods"], "400");
  EXPECT_NEAR(std::stod(s["sim_time_s"]), 0.4, 1e-9);
  EXPECT_EQ(s["deadline_misses"], "0");
  EXPECT_EQ(s["verdicts"], "3");
  EXPECT_EQ(s["verdicts_pass"], "true");
  EXPECT_EQ(s["firmware_exit_code"], "0");  // stopped cleanly by SIGTERM
  // the power-on period 0 has no SYNC: SYNC 1 .. 399 are answered
  EXPECT_EQ(s["left_accepted"], "399");
  EXPECT_EQ(s["right_accepted"], "399");
  EXPECT_EQ(s["phases"], "1");  // the stand-in stays in phase 0
  EXPECT_NE(s["command_line"].find("--seed 5"), std::string::npos);
  EXPECT_NE(s["command_line"].find("--firmware"), std::string::npos);

  // firmware.yaml: the scenario's period
  EXPECT_NE(ReadFile(out + "/firmware.yaml").find("control_period_us: 1000"), std::string::npos);
  EXPECT_FALSE(Exists(out + "/trace.csv.part"));
  EXPECT_FALSE(Exists(out + "/can.log.part"));
  EXPECT_FALSE(Exists(out + "/bus.sock"));

  // trace.csv: the recorder's header, one row per period at t = 1..400 ms
  const auto trace = Lines(ReadFile(out + "/trace.csv"));
  ASSERT_EQ(trace.size(), 401u);
  EXPECT_EQ(trace[0], TraceCsvHeader());
  const auto header = Split(trace[0], ',');
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* name : {"t", "phase", "theta_knee_l_true", "theta_knee_l_meas", "x_cop_meas",
                           "cop_pct", "bus_load"}) {
    ASSERT_TRUE(col.count(name)) << name;
  }
  std::vector<double> loads;
  for (size_t r = 1; r < trace.size(); ++r) {
    const auto f = Split(trace[r], ',');
    ASSERT_EQ(f.size(), header.size()) << "row " << r;
    EXPECT_NEAR(std::stod(f[col["t"]]), static_cast<double>(r) * 1e-3, 1e-9);
    // the phase shown by the controller's telemetry (sent from its first period on; none in
    // the power-on period)
    EXPECT_EQ(f[col["phase"]], r == 1 ? "" : "0") << "row " << r;
    loads.push_back(std::stod(f[col["bus_load"]]));
    // once the controller decoded real pot frames (telemetry at periods 20, 40, ...), its
    // angles match the true ones within the pot's quantisation and noise
    if (r > 25) {
      for (const char* joint : {"hip_l", "knee_l", "ankle_l", "hip_r", "knee_r", "ankle_r"}) {
        const double meas = std::stod(f[col[std::string("theta_") + joint + "_meas"]]);
        const double truth = std::stod(f[col[std::string("theta_") + joint + "_true"]]);
        EXPECT_NEAR(meas, truth, 0.01) << joint << " row " << r;
      }
    }
  }

  // summary's bus figures agree with the trace's bus_load column
  double load_max = 0.0, load_sum = 0.0;
  EXPECT_EQ(loads[0], 0.0);  // power-on: the bus is quiet
  for (size_t i = 1; i < loads.size(); ++i) {
    EXPECT_GT(loads[i], 0.0);
    EXPECT_LT(loads[i], 1.0);
  }
  for (double l : loads) {
    load_max = std::max(load_max, l);
    load_sum += l;
  }
  EXPECT_NEAR(std::stod(s["load_max"]), load_max, 1e-7);
  EXPECT_NEAR(std::stod(s["load_mean"]), load_sum / static_cast<double>(loads.size()), 1e-7);

  // can.log: every period is SYNC(k), then both commands, before the next SYNC
  const auto frames = ParseCanLog(out + "/can.log");
  EXPECT_EQ(std::to_string(frames.size()), s["frames"]);
  std::vector<size_t> sync_at;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(frames[i].t_us, frames[i - 1].t_us) << "time runs forward";
    }
    if (frames[i].frame.id == 0x040) sync_at.push_back(i);
  }
  ASSERT_EQ(sync_at.size(), 399u);
  for (size_t i_sync = 0; i_sync < sync_at.size(); ++i_sync) {
    const size_t k = i_sync + 1;  // SYNC k at t = k ms
    const auto& sync = frames[sync_at[i_sync]];
    EXPECT_EQ(sync.frame.data[1], static_cast<uint8_t>(k)) << "SYNC counter of period " << k;
    // delivered inside its period, after at most the e-stop frame ahead of it
    EXPECT_GE(sync.t_us, k * 1000);
    EXPECT_LT(sync.t_us, k * 1000 + 200);
    const size_t end = i_sync + 1 < sync_at.size() ? sync_at[i_sync + 1] : frames.size();
    int left = 0, right = 0, units = 0;
    for (size_t i = sync_at[i_sync] + 1; i < end; ++i) {
      left += frames[i].frame.id == 0x050;
      right += frames[i].frame.id == 0x051;
      units += frames[i].frame.id >= 0x100 && frames[i].frame.id <= 0x105;
      // commands only after the power units of this period
      if (frames[i].frame.id == 0x050) {
        EXPECT_EQ(units, 6) << "period " << k;
      }
    }
    EXPECT_EQ(left, 1) << "period " << k;
    EXPECT_EQ(right, 1) << "period " << k;
  }

  // the bus load of a period is its frames' bit-stuffed time on the wire: recompute it from
  // the logged frames with the bridge's exact bit counts, in periods 102..119 (away from the
  // controller's telemetry, which goes after its commands and may straddle the period's end)
  const br::BusProfile profile = br::DefaultBusProfile();
  for (size_t k = 102; k < 120; ++k) {
    uint64_t busy_ns = 0;
    for (const auto& f : frames) {
      if (f.t_us >= k * 1000 && f.t_us < (k + 1) * 1000) {
        busy_ns += br::DurationNs(br::ExactFrameBits(f.frame), profile);
      }
    }
    // row k + 1 (t = k + 1 ms) holds period k
    EXPECT_NEAR(loads[k], static_cast<double>(busy_ns) * 1e-6, 1e-6) << "period " << k;
    // at least SYNC, six unit frames and two commands, the hand-checked minimum: 44.6 us
    // worst case for SYNC is an upper bound, so use the 8-byte frames only: 8 x >= 50 us
    EXPECT_GT(loads[k], 8 * 0.050);
  }
}

TEST_F(RunTest, AFirmwareSilentUntilTheFirstSyncIsStartedOnceItJoinedTheBus) {
  const std::string out = root_ + "/out";
  const Invocation inv = RunShort(out, {}, {"HALEMU_FAKE_NO_BOOT=1"});
  ASSERT_EQ(inv.exit_code, 0) << inv.err;
  EXPECT_NE(inv.err.find("connected but sent no frame"), std::string::npos) << inv.err;
  auto s = Summary(out);
  EXPECT_EQ(s["left_accepted"], "399");
  // the log starts with the e-stop panel and SYNC 0
  const auto frames = ParseCanLog(out + "/can.log");
  ASSERT_GE(frames.size(), 2u);
  EXPECT_EQ(frames[0].frame.id, 0x010u);
  EXPECT_EQ(frames[1].frame.id, 0x040u);
}

TEST_F(RunTest, TheSharedMemoryBusGivesTheUserspaceBussTraceAndBusLogByteForByte) {
  // GIVEN the same run over the userspace hub and over the shared-memory bus
  ASSERT_EQ(RunShort(root_ + "/us").exit_code, 0);
  const Invocation inv =
      Halemu({"run", scenario_, "--bus", "shm", "--out", root_ + "/shm", "--firmware",
              HALEMU_FAKE_CONTROLLER, "--no-progress"});
  ASSERT_EQ(inv.exit_code, 0) << inv.err;
  auto s = Summary(root_ + "/shm");
  EXPECT_EQ(s["transport"], "shm");
  // THEN the world saw the same commands at the same times: the same trace, and the same
  // frames at the same times in can.log, whose interface column names the bus
  const std::string trace = ReadFile(root_ + "/us/trace.csv");
  ASSERT_GT(trace.size(), 1000u);
  EXPECT_TRUE(trace == ReadFile(root_ + "/shm/trace.csv"));
  std::string shm_log = ReadFile(root_ + "/shm/can.log");
  ASSERT_NE(shm_log.find(") shm "), std::string::npos);
  for (size_t at = shm_log.find(") shm "); at != std::string::npos;
       at = shm_log.find(") shm ", at)) {
    shm_log.replace(at, 6, ") userspace ");
  }
  EXPECT_TRUE(shm_log == ReadFile(root_ + "/us/can.log"));
}

TEST_F(RunTest, TheSameSeedGivesTheSameTraceAndBusLogByteForByte) {
  ASSERT_EQ(RunShort(root_ + "/a").exit_code, 0);
  ASSERT_EQ(RunShort(root_ + "/b").exit_code, 0);
  const std::string trace_a = ReadFile(root_ + "/a/trace.csv");
  ASSERT_GT(trace_a.size(), 1000u);
  EXPECT_TRUE(trace_a == ReadFile(root_ + "/b/trace.csv"));
  EXPECT_TRUE(ReadFile(root_ + "/a/can.log") == ReadFile(root_ + "/b/can.log"));
  // another seed draws other sensor noise
  ASSERT_EQ(RunShort(root_ + "/c", {"--seed", "6"}).exit_code, 0);
  EXPECT_FALSE(trace_a == ReadFile(root_ + "/c/trace.csv"));
  EXPECT_EQ(Summary(root_ + "/c")["seed"], "6");
}

TEST_F(RunTest, AControllerThatStopsAnsweringFailsTheRunWithAReason) {
  const std::string out = root_ + "/out";
  const Invocation inv =
      RunShort(out, {"--answer-timeout-ms", "300"}, {"HALEMU_FAKE_STOP_AFTER=50"});
  EXPECT_EQ(inv.exit_code, 1) << inv.err;
  auto s = Summary(out);
  EXPECT_EQ(s["pass"], "false");
  EXPECT_EQ(s["deadline_misses"], "1");
  // SYNC 1 .. 50 answered, 51 not
  EXPECT_NE(s["failures"].find("did not answer SYNC 51"), std::string::npos) << s["failures"];
  // a hung controller is a lost one (issue 21): the world goes on without it, here to the
  // scenario's end (0.4 s, within the 3 s watched by default): header + 400 periods
  EXPECT_EQ(s["periods"], "400");
  EXPECT_EQ(Lines(ReadFile(out + "/trace.csv")).size(), 401u);
  const std::string summary = ReadFile(out + "/summary.json");
  EXPECT_NE(summary.find("\"controller_lost\", \"detail\": \"no answer within --answer-timeout-ms 300 "
                         "(running: hung)\""),
            std::string::npos)
      << summary;
}

TEST_F(RunTest, AfterAHungControllerTheWorldGoesOnForTheStatedTimeAndTheReplaySaysSo) {
  // GIVEN a 5 s scenario whose controller stops answering after SYNC 50
  const std::string longer = root_ + "/long.yaml";
  std::string text = kShortScenario;
  text.replace(text.find("duration_s: 0.4"), 15, "duration_s: 5");
  WriteFile(longer, text);
  const std::string out = root_ + "/out";
  const Invocation inv =
      Halemu({"run", longer, "--bus", "userspace", "--out", out, "--firmware",
              HALEMU_FAKE_CONTROLLER, "--no-progress", "--answer-timeout-ms", "300",
              "--after-loss-s", "0.75", "--stop-grace-ms", "1500", "--startup-timeout-ms", "4000"},
             {"HALEMU_FAKE_STOP_AFTER=50"});
  EXPECT_EQ(inv.exit_code, 1) << inv.err;
  auto s = Summary(out);
  // THEN the power-on period, 50 answered, the unanswered 51st, and 0.75 s (750 periods)
  // after it: 801 periods, not the scenario's 5000
  EXPECT_EQ(s["periods"], "801");
  EXPECT_EQ(Lines(ReadFile(out + "/trace.csv")).size(), 802u);
  // AND the replay command carries every option that shaped the run
  for (const char* option : {"--after-loss-s 0.75", "--stop-grace-ms 1500",
                             "--startup-timeout-ms 4000", "--answer-timeout-ms 300"}) {
    EXPECT_NE(s["command_line"].find(option), std::string::npos) << s["command_line"];
  }
}

TEST_F(RunTest, AnAfterLossTimeOutsideItsRangeIsRefused) {
  const Invocation inv = RunShort(root_ + "/out", {"--after-loss-s", "-1"});
  EXPECT_EQ(inv.exit_code, 2) << inv.err;
  EXPECT_NE(inv.err.find("--after-loss-s"), std::string::npos) << inv.err;
}

TEST_F(RunTest, AFirmwareThatDiesFailsTheRunWithItsExitCodeAndStderr) {
  const std::string out = root_ + "/out";
  const Invocation inv = RunShort(out, {}, {"HALEMU_FAKE_EXIT_AFTER=30"});
  EXPECT_EQ(inv.exit_code, 1) << inv.err;
  auto s = Summary(out);
  EXPECT_EQ(s["pass"], "false");
  EXPECT_EQ(s["firmware_exit_code"], "1");
  EXPECT_NE(s["firmware_stderr_tail"].find("safe-state exit after 30 SYNCs"), std::string::npos);
  EXPECT_NE(s["failures"].find("the firmware ended during the run (exit code 1)"),
            std::string::npos)
      << s["failures"];
  EXPECT_NE(inv.err.find("exit code 1"), std::string::npos);
  // what was recorded stays, and the world went on without it to the scenario's end (0.4 s,
  // within the 3 s watched after a controller loss): header + 400 periods
  EXPECT_EQ(Lines(ReadFile(out + "/trace.csv")).size(), 401u);
}

TEST_F(RunTest, AFirmwareKilledMidRunLeavesTheUnitsToDropTorqueAfterTheirTimeout) {
  // GIVEN a controller holding both knees at -20 N m that is SIGKILLed at SYNC 100
  const std::string longer = root_ + "/long.yaml";
  std::string text = kShortScenario;
  text.replace(text.find("duration_s: 0.4"), 15, "duration_s: 5");
  // units whose watchdog cuts the torque (the suit's default holds instead: docs/safety.md,
  // "The suit's safe states"; plant_power_unit_test.cpp checks the hold)
  // and a gear that back-drives at 0.3 N m, so what is left after the drop is the motor's
  // torque, not the gear's back-drive friction (3 N m breakaway by default: model.md, "A
  // power unit that is off")
  text +=
      "suit:\n  power_units:\n    all: {timeout_action: torque_off, backdrive_breakaway_Nm: 0.3,"
      " backdrive_kinetic_Nm: 0.3, backdrive_viscous_Nms_per_rad: 0.05}\n";
  WriteFile(longer, text);
  const std::string out = root_ + "/out";
  const Invocation inv =
      Halemu({"run", longer, "--bus", "userspace", "--out", out, "--firmware",
              HALEMU_FAKE_CONTROLLER, "--no-progress"},
             {"HALEMU_FAKE_KNEE_NM=-20", "HALEMU_FAKE_KILL_AFTER=100"});
  // THEN the run fails, naming the kill
  EXPECT_EQ(inv.exit_code, 1) << inv.err;
  auto s = Summary(out);
  EXPECT_EQ(s["pass"], "false");
  EXPECT_NE(ReadFile(out + "/summary.json").find("\"signal\": 9"), std::string::npos);
  EXPECT_NE(s["failures"].find("the firmware ended during the run (killed by signal 9"),
            std::string::npos)
      << s["failures"];
  EXPECT_NE(ReadFile(out + "/summary.json").find("\"controller_lost\""), std::string::npos);
  // the last command in can.log, and nothing commanded after it
  const auto frames = ParseCanLog(out + "/can.log");
  uint64_t last_cmd_us = 0;
  int syncs_after = 0;
  for (const auto& f : frames) {
    if (f.frame.id == 0x050 || f.frame.id == 0x051) last_cmd_us = f.t_us;
  }
  for (const auto& f : frames) syncs_after += f.frame.id == 0x040 && f.t_us > last_cmd_us;
  ASSERT_GT(last_cmd_us, 90000u);
  ASSERT_LT(last_cmd_us, 110000u);
  // SYNC and the devices went on for the 3 s watched after the loss (to ~3.1 s)
  EXPECT_GT(syncs_after, 2900);
  EXPECT_LT(syncs_after, 3100);
  // the units hold the last command until their 50 ms timeout (docs/conventions.md), then
  // drop it: the trace's applied knee torque, read against the last command's time. Off,
  // the joint still feels the gear's back-drive friction (0.3 N m + 0.05 N m s/rad, set
  // above) and the current loop's 1.5 ms lag: < 0.5 N m 12 ms after the timeout
  const auto lines = Lines(ReadFile(out + "/trace.csv"));
  ASSERT_GT(lines.size(), 3000u);
  EXPECT_EQ(std::to_string(lines.size() - 1), s["periods"]);
  const auto header = Split(lines[0], ',');
  size_t t_col = 0, knee_col = 0;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "t") t_col = i;
    if (header[i] == "tau_knee_l_applied") knee_col = i;
  }
  ASSERT_GT(knee_col, 0u);
  double held_Nm = 0.0, dropped_max_Nm = 0.0;
  for (size_t r = 1; r < lines.size(); ++r) {
    const auto row = Split(lines[r], ',');
    const double t_us = std::stod(row[t_col]) * 1e6;
    const double tau = std::stod(row[knee_col]);
    // 45 ms after the last command: still the commanded torque (less friction)
    if (std::fabs(t_us - (static_cast<double>(last_cmd_us) + 45000.0)) < 500.0) held_Nm = tau;
    // from 12 ms after the timeout on: off
    if (t_us > static_cast<double>(last_cmd_us) + 62000.0) {
      dropped_max_Nm = std::max(dropped_max_Nm, std::fabs(tau));
    }
  }
  EXPECT_NEAR(held_Nm, -20.0, 1.0);
  EXPECT_LT(dropped_max_Nm, 0.5);
  // the files are final and complete (no .part left)
  EXPECT_FALSE(Exists(out + "/trace.csv.part"));
  EXPECT_FALSE(Exists(out + "/can.log.part"));
}

TEST_F(RunTest, CorruptCommandsAreDroppedAndCountedLikeARealDrive) {
  const std::string out = root_ + "/out";
  const Invocation inv = RunShort(out, {}, {"HALEMU_FAKE_CORRUPT_EVERY=10"});
  EXPECT_EQ(inv.exit_code, 0) << inv.err;
  auto s = Summary(out);
  // every 10th of the 399 left commands had a broken CRC; the counter skip after each is
  // within the tolerated step, so the rest are applied
  EXPECT_EQ(s["left_dropped_e2e"], "39");
  EXPECT_EQ(s["left_accepted"], "360");
  EXPECT_EQ(s["right_accepted"], "399");
  EXPECT_EQ(s["right_dropped"], "0");
}

TEST_F(RunTest, CtrlCStopsTheRunWithCompleteOutputsMarkedInterrupted) {
  const std::string longer = root_ + "/long.yaml";
  std::string text = kShortScenario;
  text.replace(text.find("duration_s: 0.4"), 15, "duration_s: 30");
  WriteFile(longer, text);
  const std::string out = root_ + "/out";
  const Invocation inv = Halemu({"run", longer, "--bus", "userspace", "--out", out, "--firmware",
                                 HALEMU_FAKE_CONTROLLER, "--no-progress", "--rtf", "1"},
                                {}, 1500);
  auto s = ExpectInterrupted(inv, out);
  // stopped by SIGTERM (0), or, on a loaded machine, it noticed the missing SYNC first (1)
  EXPECT_TRUE(s["firmware_exit_code"] == "0" || s["firmware_exit_code"] == "1")
      << s["firmware_exit_code"] << ": " << s["firmware_stderr_tail"];
  // the trace is complete up to the last period run
  const std::string trace = ReadFile(out + "/trace.csv");
  ASSERT_FALSE(trace.empty());
  EXPECT_EQ(trace.back(), '\n');
  const size_t rows = Lines(trace).size() - 1;
  EXPECT_EQ(std::to_string(rows), s["periods"]);
  EXPECT_LT(rows, 30000u);
}

TEST_F(RunTest, CtrlCWhileWaitingForTheFirmwareEndsItAndLeavesAValidEmptyRun) {
  // a firmware that takes 5 s to come up: halemu is still waiting for it when Ctrl-C comes
  const std::string out = root_ + "/out";
  const Invocation inv =
      RunShort(out, {}, {"HALEMU_FAKE_BOOT_DELAY_MS=5000"}, kInterruptOnFirmwareStart);
  auto s = ExpectInterrupted(inv, out);
  // not one period ran: a trace of its header alone, an empty bus log, the stand-in stopped
  // by halemu's SIGTERM: in its boot (its handler: exit 0), or, on a slow machine (the
  // sanitized tree), before its handler was even installed (the signal's default action)
  EXPECT_EQ(s["periods"], "0");
  EXPECT_TRUE(s["firmware_status"] == "exit code 0" ||
              s["firmware_status"].rfind("killed by signal 15", 0) == 0)
      << s["firmware_status"] << ": " << s["firmware_stderr_tail"];
  const std::string trace = ReadFile(out + "/trace.csv");
  EXPECT_EQ(Lines(trace).size(), 1u);
  EXPECT_EQ(trace.back(), '\n');
  EXPECT_TRUE(Exists(out + "/can.log"));
  EXPECT_FALSE(Exists(out + "/trace.csv.part"));
  EXPECT_FALSE(Exists(out + "/summary.json.part"));
}

TEST_F(RunTest, CtrlCWhileTheOutputsAreWrittenLeavesThemCompleteAndTheRunAsItWas) {
  // the run is over (firmware stopped) when Ctrl-C comes: before anything is written, and
  // between summary.json and report.html; either way every output is written in full
  for (const char* moment : {"outputs", "report"}) {
    SCOPED_TRACE(moment);
    const std::string out = root_ + "/out-" + moment;
    const Invocation inv = RunShort(out, {}, {std::string("HALEMU_TEST_SIGINT_AT=") + moment});
    EXPECT_EQ(inv.exit_code, 0) << inv.err;
    const pid_t fw = FirmwarePid(inv.out);
    ASSERT_GT(fw, 0) << inv.out;
    EXPECT_TRUE(ProcessGone(fw));
    auto s = Summary(out);
    EXPECT_EQ(s["interrupted"], "false");
    EXPECT_EQ(s["pass"], "true");
    EXPECT_EQ(s["periods"], "400");
    EXPECT_EQ(Lines(ReadFile(out + "/trace.csv")).size(), 401u);
    const std::string report = ReadFile(out + "/report.html");
    EXPECT_NE(report.find("</html>"), std::string::npos) << "report.html incomplete";
    for (const char* part :
         {"/trace.csv.part", "/can.log.part", "/summary.json.part", "/report.html.part"}) {
      EXPECT_FALSE(Exists(out + part)) << part;
    }
  }
}

TEST_F(RunTest, RealtimeFollowsTheFirmwaresOwnSyncAndReportsItsTiming) {
  // no timing is asserted (a loaded machine is slow): the mode, the sync source, the outputs
  const std::string out = root_ + "/out";
  const Invocation inv = RunShort(out, {"--mode", "realtime"});
  EXPECT_TRUE(inv.exit_code == 0 || inv.exit_code == 1) << inv.err;
  auto s = Summary(out);
  EXPECT_EQ(s["mode"], "realtime");
  EXPECT_NE(s["firmware_args"].find("--sync internal"), std::string::npos) << s["firmware_args"];
  EXPECT_EQ(s["periods"], "400");
  EXPECT_GT(std::stoi(s["realtime_syncs"]), 0);
  EXPECT_EQ(s["firmware_exit_code"], "0");
  EXPECT_EQ(Lines(ReadFile(out + "/trace.csv")).size(), 401u);
  // every SYNC in can.log is the firmware's, and the devices answered some of them
  const auto frames = ParseCanLog(out + "/can.log");
  int syncs = 0, units = 0;
  for (const auto& f : frames) {
    syncs += f.frame.id == 0x040;
    units += f.frame.id >= 0x100 && f.frame.id <= 0x105;
  }
  // (a SYNC heard while the run was starting is logged but not timed)
  EXPECT_GE(syncs, std::stoi(s["realtime_syncs"]));
  EXPECT_LE(syncs, std::stoi(s["realtime_syncs"]) + 2);
  EXPECT_GT(units, 0);
}

TEST_F(RunTest, AClassicCanProfileAt250HzCarriesClassicFramesOnly) {
  const std::string scenario = root_ + "/classic.yaml";
  std::string text = kShortScenario;
  text += "control_period_s: 0.004\n";
  WriteFile(scenario, text);
  const std::string out = root_ + "/out";
  const Invocation inv =
      Halemu({"run", scenario, "--bus", "userspace", "--out", out, "--firmware",
              HALEMU_FAKE_CONTROLLER, "--no-progress", "--bus-profile", "classic:1M:250"});
  ASSERT_EQ(inv.exit_code, 0) << inv.err;
  auto s = Summary(out);
  EXPECT_EQ(s["periods"], "100");  // 0.4 s at 4 ms
  EXPECT_NE(s["firmware_args"].find("--frame-format classic"), std::string::npos);
  const auto frames = ParseCanLog(out + "/can.log");
  ASSERT_FALSE(frames.empty());
  int syncs = 0;
  for (const auto& f : frames) {
    EXPECT_FALSE(f.frame.IsFd()) << std::hex << f.frame.id;
    syncs += f.frame.id == 0x040;
  }
  EXPECT_EQ(syncs, 99);  // after the power-on period
  // 1 Mbit/s classic: an 8-byte frame takes >= 111 bits = 111 us; a period has at least
  // SYNC + 6 unit frames + 2 commands, over 4 ms
  EXPECT_GT(std::stod(s["load_mean"]), 8 * 111e-6 / 4e-3);
  // a firmware sending FD frames on it is told, not unheard
  const Invocation fd =
      Halemu({"run", scenario, "--bus", "userspace", "--out", root_ + "/fd", "--firmware",
              HALEMU_FAKE_CONTROLLER, "--no-progress", "--bus-profile", "classic:1M:250"},
             {"HALEMU_FAKE_FORCE_FD=1"});
  EXPECT_EQ(fd.exit_code, 1);
  EXPECT_NE(fd.err.find("is CAN FD but the bus profile is classic"), std::string::npos) << fd.err;
}

TEST_F(RunTest, TheTherapistsEstopIsSentPressedFromItsTimeOn) {
  const std::string out = root_ + "/out";
  ASSERT_EQ(RunShort(out, {"--estop-at", "0.1"}).exit_code, 0);
  // ESTOP_STATUS: bit 12 = ESTOP_PRESSED; every 10 ms from 1 ms (the first SYNC), and the
  // press at once (>= 5 ms after the last frame, 91 ms): at 100 ms, then every 10 ms
  const auto frames = ParseCanLog(out + "/can.log");
  uint64_t last_us = 0;
  int released = 0, pressed = 0;
  uint64_t first_pressed_us = 0;
  for (const auto& f : frames) {
    if (f.frame.id != 0x010) continue;
    const bool is_pressed = (f.frame.data[1] & 0x10) != 0;
    if (is_pressed && pressed++ == 0) first_pressed_us = f.t_us;
    if (!is_pressed) {
      ++released;
      EXPECT_LT(f.t_us, 100000u);
    }
    if (last_us != 0 && f.t_us / 1000 != 100) {
      EXPECT_NEAR(static_cast<double>(f.t_us - last_us), 10000.0, 100.0);
    }
    last_us = f.t_us;
  }
  EXPECT_EQ(released, 10);  // 1, 11, ..., 91 ms
  EXPECT_EQ(pressed, 30);   // 100 .. 390 ms
  EXPECT_GE(first_pressed_us, 100000u);
  EXPECT_LT(first_pressed_us, 100200u);
  EXPECT_NE(ReadFile(out + "/summary.json").find("estop_pressed"), std::string::npos);
}

TEST_F(RunTest, ABadScenarioIsExitTwoNamingTheKeyAndLeavesNoSummary) {
  const std::string bad = root_ + "/bad.yaml";
  WriteFile(bad, "name: bad\nduration_s: 1\nwearer: {height_m: 1.6, mass_kg: 500}\n");
  const std::string out = root_ + "/out";
  // an earlier run's summary in the folder must not survive as if it were this run's
  ASSERT_EQ(mkdir(out.c_str(), 0755), 0);
  WriteFile(out + "/summary.json", "{\"pass\": true}\n");
  const Invocation inv = Halemu({"run", bad, "--bus", "userspace", "--out", out, "--firmware",
                                 HALEMU_FAKE_CONTROLLER, "--no-progress"});
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_NE(inv.err.find("wearer.mass_kg"), std::string::npos) << inv.err;
  EXPECT_NE(inv.err.find("bad.yaml:3"), std::string::npos) << inv.err;
  EXPECT_FALSE(Exists(out + "/summary.json"));
  EXPECT_FALSE(Exists(out + "/trace.csv"));
}

TEST_F(RunTest, AMissingFirmwareBinaryIsExitTwo) {
  const std::string out = root_ + "/out";
  const Invocation inv = Halemu({"run", scenario_, "--bus", "userspace", "--out", out, "--firmware",
                                 root_ + "/no-such-firmware", "--no-progress"});
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_NE(inv.err.find("firmware binary not found"), std::string::npos) << inv.err;
  EXPECT_NE(inv.err.find("no-such-firmware"), std::string::npos) << inv.err;
  EXPECT_FALSE(Exists(out + "/summary.json"));
}

TEST_F(RunTest, AFirmwareThatEndsBeforeTheFirstSyncIsABrokenSetup) {
  const std::string out = root_ + "/out";
  const Invocation inv = Halemu({"run", scenario_, "--bus", "userspace", "--out", out, "--firmware",
                                 "/bin/false", "--no-progress"});
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_NE(inv.err.find("ended before the run started (exit code 1)"), std::string::npos)
      << inv.err;
  EXPECT_FALSE(Exists(out + "/summary.json"));
  EXPECT_FALSE(Exists(out + "/trace.csv"));
}

TEST_F(RunTest, BadOptionsAreExitTwo) {
  const std::string out = root_ + "/out";
  // a bus profile at another rate than the scenario's control period
  Invocation inv = RunShort(out, {"--bus-profile", "classic:1M:250"});
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_NE(inv.err.find("control_period_us"), std::string::npos) << inv.err;
  // an interface that does not exist
  inv = Halemu({"run", scenario_, "--bus", "socketcan:halemu-none0", "--out", out, "--firmware",
                HALEMU_FAKE_CONTROLLER, "--no-progress"});
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_NE(inv.err.find("halemu-none0"), std::string::npos) << inv.err;
  // a userspace bus socket another hub already serves
  {
    br::UserspaceBusHub other(root_ + "/busy.sock");
    std::string error;
    ASSERT_TRUE(other.Start(&error)) << error;
    inv = Halemu({"run", scenario_, "--bus", "userspace:" + root_ + "/busy.sock", "--out", out,
                  "--firmware", HALEMU_FAKE_CONTROLLER, "--no-progress"});
    EXPECT_EQ(inv.exit_code, 2);
    EXPECT_NE(inv.err.find("busy.sock"), std::string::npos) << inv.err;
    other.Stop();
  }
  // an unknown option
  inv = Halemu({"run", scenario_, "--no-such-option"});
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_FALSE(Exists(out + "/summary.json"));
}

}  // namespace
}  // namespace halemu::emu
