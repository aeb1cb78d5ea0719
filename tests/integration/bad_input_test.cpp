// SPDX-License-Identifier: MIT
// Bad input, one row per class (issue 9): the real `halemu` and `hal-firmware` executables
// given a missing or unreadable file, malformed YAML, an unknown key, a wrong type, a NaN or
// negative mass, a threshold outside its range (a firmware override: at the scenario's own
// line), a tab in the indentation, a fault trigger past the end of the run, a negative
// --seed, an unknown fault type, a CAN interface that
// does not exist, a bus socket already in use; and the DBC checker given a DBC that
// disagrees with the codec. Each: exit code 2 (hal-firmware's missing interface: its
// documented bus-error code 3), a message naming the file, the field and the allowed range,
// and no file left in the output folder that looks like a result (summary.json, trace.csv,
// can.log or their .part).
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "halemu/bridge/userspace_bus.hpp"
#include "process.hpp"

namespace {

using halemu::test::Exists;
using halemu::test::ReadFile;
using halemu::test::WriteFile;

// the files of a folder ("" entries skipped)
std::vector<std::string> Listing(const std::string& dir) {
  std::vector<std::string> names;
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return names;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  closedir(d);
  return names;
}

// runs argv[0] with argv, stdout and stderr to files in tmp, environment without HALEMU_*
using Result = halemu::test::ProcessResult;
using halemu::test::RunProcess;

/// One class of bad input.
struct BadInput {
  const char* name;      ///< the class
  const char* program;   ///< "halemu" or "hal-firmware"
  const char* file;      ///< the input file's contents ("" = none written)
  /// how the input is given: "file" (written as bad.yaml), "missing" (a name that does not
  /// exist), "directory" (a folder where the file should be), "unreadable" (mode 000)
  const char* how;
  std::vector<std::string> extra;     ///< more arguments (after the file)
  int exit_code;                      ///< expected exit code
  std::vector<std::string> messages;  ///< each must appear on stderr ("@" = the file's path)
};

// gtest's name for a row in its messages
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.program << ": " << c.name; }

constexpr char kScenarioHead[] =
    "name: bad-input\nduration_s: 0.2\nstart: {posture: seated, settle_s: 0.0}\n";

std::vector<BadInput> Cases() {
  return {
      // halemu run SCENARIO
      {"missing file", "halemu", "", "missing", {}, 2, {"@", "cannot open"}},
      {"unreadable file (a folder)", "halemu", "", "directory", {}, 2, {"@", "cannot read", "directory"}},
      {"unreadable file (mode 000)", "halemu", kScenarioHead, "unreadable", {}, 2, {"@"}},
      {"malformed YAML", "halemu", "name: x\nduration_s: [1, 2\nseed: 3\n", "file", {}, 2,
       {"@:", "YAML syntax error"}},
      {"unknown key", "halemu", "name: x\nwearer: {heigth_m: 1.6}\n", "file", {}, 2,
       {"@:2:", "wearer.heigth_m", "unknown key"}},
      {"wrong type", "halemu", "name: x\nduration_s: ten\n", "file", {}, 2,
       {"@:2:", "duration_s"}},
      {"NaN mass", "halemu", "name: x\nwearer: {mass_kg: .nan}\n", "file", {}, 2,
       {"@:2:", "wearer.mass_kg", "30", "150"}},
      {"negative mass", "halemu", "name: x\nwearer: {mass_kg: -68}\n", "file", {}, 2,
       {"@:2:", "wearer.mass_kg", "30", "150"}},
      {"negative chair height", "halemu", "name: x\nchair: {height_m: -0.45}\n", "file", {}, 2,
       {"@:2:", "chair.height_m", "0.3", "0.7"}},
      {"firmware threshold outside its range", "halemu",
       "name: x\nduration_s: 0.2\nfirmware: {overrides: {start_hip_rad: 3.0}}\n", "file", {}, 2,
       {"@:3: firmware.overrides", "start_hip_rad", "allowed [1.6, 2.2]"}},
      {"tab in the indentation", "halemu", "name: x\nwearer:\n\theight_m: 1.6\n", "file", {}, 2,
       {"@:3:", "a tab in the indentation"}},
      {"fault trigger past the end of the run", "halemu",
       "name: x\nduration_s: 0.2\nfaults:\n  - {id: W3, at_s: 5}\n", "file", {}, 2,
       {"@:4:", "at_s", "past the end of the run", "[0, 0.2)"}},
      {"negative seed", "halemu", kScenarioHead, "file", {"--seed", "-1"}, 2,
       {"--seed", "'-1'", "[0, 18446744073709551615]"}},
      {"unknown fault type", "halemu", "name: x\nfaults:\n  - {id: Q42, at_s: 1.0}\n", "file",
       {}, 2, {"@:3:", "faults"}},
      {"CAN interface that does not exist", "halemu", kScenarioHead, "file",
       {"--bus", "socketcan:halemu-none0"}, 2, {"halemu-none0", "no SocketCAN interface"}},
      // hal-firmware --config FILE
      {"missing file", "hal-firmware", "", "missing", {}, 2, {"@"}},
      {"unreadable file (a folder)", "hal-firmware", "", "directory", {}, 2,
       {"@", "cannot read", "directory"}},
      {"malformed YAML", "hal-firmware", "shank_mass_kg: [6.6\n", "file", {}, 2, {"@:"}},
      {"unknown key", "hal-firmware", "shank_mas_kg: 6.6\n", "file", {}, 2,
       {"@:1:1: shank_mas_kg: unknown key"}},
      {"wrong type", "hal-firmware", "control_period_us: fast\n", "file", {}, 2,
       {"@:1:", "control_period_us"}},
      {"NaN mass", "hal-firmware", "shank_mass_kg: .nan\n", "file", {}, 2,
       {"@:1:", "shank_mass_kg"}},
      {"negative mass", "hal-firmware", "shank_mass_kg: -6.6\n", "file", {}, 2,
       {"@:1:", "shank_mass_kg", "allowed [1, 20]"}},
      {"threshold outside its range", "hal-firmware", "start_hip_rad: 3.0\n", "file", {}, 2,
       {"@:1:", "start_hip_rad", "allowed [1.6, 2.2]"}},
      // hal-firmware --can IFACE: a bus error by its documented exit codes (3), named
      {"CAN interface that does not exist", "hal-firmware", "{}\n", "file",
       {"--can", "socketcan:halemu-none0"}, 3, {"halemu-none0"}},
  };
}

class BadInputTest : public ::testing::TestWithParam<BadInput> {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/halemu-bad-input-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
  }
  void TearDown() override {
    if (!root_.empty() && !HasFailure()) {
      chmod((root_ + "/bad.yaml").c_str(), 0644);
      const std::string cmd = "rm -rf '" + root_ + "'";
      (void)std::system(cmd.c_str());
    }
  }
  std::string root_;
};

TEST_P(BadInputTest, IsExitTwoNamingFileFieldAndRangeWithNoResultLeft) {
  const BadInput& c = GetParam();
  const std::string file = root_ + "/bad.yaml";
  const std::string how = c.how;
  if (how == "directory") {
    ASSERT_EQ(mkdir(file.c_str(), 0755), 0);
  } else if (how != "missing") {
    WriteFile(file, c.file);
  }
  if (how == "unreadable") {
    ASSERT_EQ(chmod(file.c_str(), 0), 0);
    if (geteuid() == 0) GTEST_SKIP() << "root reads a mode-000 file (the folder row covers it)";
  }
  const std::string out = root_ + "/out";
  // the row's own --bus / --can replaces the default one
  const bool own_bus = !c.extra.empty() && (c.extra[0] == "--bus" || c.extra[0] == "--can");
  std::vector<std::string> args;
  if (std::string(c.program) == "halemu") {
    args = {HALEMU_EXE, "run", file, "--out", out, "--firmware", HALEMU_FIRMWARE_BINARY,
            "--no-progress"};
    if (!own_bus) args.insert(args.end(), {"--bus", "userspace"});
  } else {
    args = {HALEMU_FIRMWARE_BINARY, "--config", file};
    if (!own_bus) args.insert(args.end(), {"--can", "loopback:bad-input"});
  }
  args.insert(args.end(), c.extra.begin(), c.extra.end());
  const Result r = RunProcess(args, root_);

  EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
  for (std::string m : c.messages) {
    const size_t at = m.find('@');
    if (at != std::string::npos) m.replace(at, 1, file);
    EXPECT_NE(r.err.find(m), std::string::npos) << "missing '" << m << "' in:\n" << r.err;
  }
  // nothing that looks like a result: no summary, trace or bus log, finished or partial
  for (const std::string& name : Listing(out)) {
    EXPECT_TRUE(name == "firmware.yaml" || name == "firmware.stderr")
        << c.name << ": " << out << "/" << name << " left behind";
  }
  EXPECT_FALSE(Exists(out + "/summary.json"));
}

std::string RowName(const ::testing::TestParamInfo<BadInput>& info) {
  std::string n = std::string(info.param.program) + "_" + info.param.name;
  for (char& ch : n) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return n;
}

INSTANTIATE_TEST_SUITE_P(Classes, BadInputTest, ::testing::ValuesIn(Cases()), RowName);

// A bus socket already in use (a hub serves it): halemu refuses, exit 2, naming the socket.
TEST(BadInput, ABusSocketAlreadyInUseIsExitTwoNamingIt) {
  char tmpl[] = "/tmp/halemu-bad-input-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string root = tmpl;
  WriteFile(root + "/s.yaml", kScenarioHead);
  halemu::bridge::UserspaceBusHub other(root + "/busy.sock");
  std::string error;
  ASSERT_TRUE(other.Start(&error)) << error;
  const Result r =
      RunProcess({HALEMU_EXE, "run", root + "/s.yaml", "--bus", "userspace:" + root + "/busy.sock",
                  "--out", root + "/out", "--firmware", HALEMU_FIRMWARE_BINARY, "--no-progress"},
                 root);
  other.Stop();
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(root + "/busy.sock"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists(root + "/out/summary.json"));
  EXPECT_FALSE(Exists(root + "/out/trace.csv.part"));
  const std::string cmd = "rm -rf '" + root + "'";
  (void)std::system(cmd.c_str());
}

// A DBC that disagrees with the codec: the checker names the message, the signal and both
// values, and fails.
TEST(BadInput, ADbcThatDisagreesWithTheCodecIsNamedSignalBySignal) {
  char tmpl[] = "/tmp/halemu-bad-input-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string root = tmpl;
  std::string dbc = ReadFile(HALEMU_PROTOCOL_DBC);
  // the knee torque's factor 0.01 -> 0.02 in TORQUE_CMD_L
  const std::string from = " SG_ TORQUE_KNEE : 32|16@1- (0.01,0) [-100|100]";
  const size_t at = dbc.find(from);
  ASSERT_NE(at, std::string::npos);
  dbc.replace(at, from.size(), " SG_ TORQUE_KNEE : 32|16@1- (0.02,0) [-100|100]");
  WriteFile(root + "/bad.dbc", dbc);
  const Result r = RunProcess(
      {"/usr/bin/python3", HALEMU_DBC_CHECK, root + "/bad.dbc", HALEMU_TABLE_DUMP}, root);
  EXPECT_NE(r.exit_code, 0);
  const std::string out = ReadFile(root + "/stdout.txt") + r.err;
  EXPECT_NE(out.find("TORQUE_KNEE"), std::string::npos) << out;
  EXPECT_NE(out.find("factor"), std::string::npos) << out;
  const std::string cmd = "rm -rf '" + root + "'";
  (void)std::system(cmd.c_str());
}

// A DBC that declares one message classic while the default profile sends it as CAN FD with
// bit-rate switch: the checker names the message and the attribute, and fails.
TEST(BadInput, ADbcThatDeclaresAClassicFrameInTheFdProfileIsNamed) {
  char tmpl[] = "/tmp/halemu-bad-input-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string root = tmpl;
  std::string dbc = ReadFile(HALEMU_PROTOCOL_DBC);
  // SYNC (0x40 = 64) as StandardCAN, without BRS
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"BA_ \"VFrameFormat\" BO_ 64 14;",
                                            "BA_ \"VFrameFormat\" BO_ 64 0;"},
        {"BA_ \"CANFD_BRS\" BO_ 64 1;", "BA_ \"CANFD_BRS\" BO_ 64 0;"}}) {
    const size_t at = dbc.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    dbc.replace(at, from.size(), to);
  }
  WriteFile(root + "/bad.dbc", dbc);
  const Result r = RunProcess(
      {"/usr/bin/python3", HALEMU_DBC_CHECK, root + "/bad.dbc", HALEMU_TABLE_DUMP}, root);
  EXPECT_NE(r.exit_code, 0);
  const std::string out = ReadFile(root + "/stdout.txt") + r.err;
  EXPECT_NE(out.find("SYNC: VFrameFormat"), std::string::npos) << out;
  EXPECT_NE(out.find("SYNC: CANFD_BRS"), std::string::npos) << out;
  const std::string cmd = "rm -rf '" + root + "'";
  (void)std::system(cmd.c_str());
}

}  // namespace
