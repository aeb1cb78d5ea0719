// SPDX-License-Identifier: MIT
// The units `halemu run` is built from, each on its own: the file utilities, the output
// writers (trace.csv / can.log through their .part files), the firmware link (the bus chosen
// and refused, the firmware process started, seen dead and stopped) and the fault schedule
// (faults checked before the run, command frames through their bus faults).
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "cpu_placement.hpp"
#include "halemu/emu/app/child_process.hpp"
#include "fault_schedule.hpp"
#include "firmware_link.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/bridge/protocol_frame.hpp"
#include "process.hpp"
#include "run_files.hpp"
#include "run_recording.hpp"

namespace halemu::emu::run {
namespace {

namespace br = halemu::bridge;
using test::Exists;
using test::ReadFile;
using test::WriteFile;

// ---- run_files ----

TEST(RunFiles, ShellQuoteLeavesPlainWordsAndQuotesTheRestSoAShellGivesThemBack) {
  EXPECT_EQ(ShellQuote("worlds/clinical-trial.yaml"), "worlds/clinical-trial.yaml");
  EXPECT_EQ(ShellQuote("a b"), "'a b'");
  EXPECT_EQ(ShellQuote(""), "''");
  // the shell's own reading of the quoted text is the text
  const std::string nasty = "it's $HOME; \"x\"";
  const test::ProcessResult r = test::RunProcess(
      {"/bin/sh", "-c", "printf %s " + ShellQuote(nasty)}, test::MakeTempDir("run-files"));
  EXPECT_EQ(r.out, nasty);
}

TEST(RunFiles, DirnameAbsoluteAndMakeDirs) {
  EXPECT_EQ(Dirname("a/b/c"), "a/b");
  EXPECT_EQ(Dirname("c"), ".");
  EXPECT_EQ(Dirname("/c"), "/");
  EXPECT_EQ(Absolute("/x/y"), "/x/y");
  char cwd[4096];
  ASSERT_NE(getcwd(cwd, sizeof cwd), nullptr);
  EXPECT_EQ(Absolute("x"), std::string(cwd) + "/x");
  const std::string dir = test::MakeTempDir("run-files");
  std::string error;
  ASSERT_TRUE(MakeDirs(dir + "/p/q/r", &error)) << error;
  EXPECT_TRUE(IsDirectory(dir + "/p/q/r"));
  WriteFile(dir + "/file", "x");
  EXPECT_FALSE(MakeDirs(dir + "/file/sub", &error));
  EXPECT_NE(error.find(dir + "/file/"), std::string::npos) << error;
}

TEST(RunFiles, RemoveOutputsRemovesAnEarlierRunsResultsAndNothingElse) {
  const std::string dir = test::MakeTempDir("run-files");
  for (const char* name : {"summary.json", "trace.csv", "can.log", "report.html",
                           "trace.csv.part", "notes.txt"}) {
    WriteFile(dir + "/" + name, "old");
  }
  RemoveOutputs(dir);
  for (const char* name : {"summary.json", "trace.csv", "can.log", "report.html",
                           "trace.csv.part"}) {
    EXPECT_FALSE(Exists(dir + "/" + name)) << name;
  }
  EXPECT_TRUE(Exists(dir + "/notes.txt"));
}

// ---- run_recording ----

TraceRow RowAt(double t_s) {
  TraceRow row;
  row.t_s = t_s;
  return row;
}

TEST(RunRecording, WritesThroughPartFilesAndNamesThemOnlyWhenFinished) {
  const std::string dir = test::MakeTempDir("run-rec");
  RunRecording rec;
  ASSERT_TRUE(rec.Open(dir, true, "userspace"));
  br::Frame f;
  f.id = 0x040;
  f.len = 1;
  f.data[0] = 7;
  f.t_us = 1001;
  rec.Frame(f);
  for (int i = 0; i < 3; ++i) rec.Row(RowAt(0.001 * i));
  EXPECT_EQ(rec.Rows(), 3u);
  EXPECT_FALSE(Exists(dir + "/trace.csv"));
  EXPECT_FALSE(Exists(dir + "/can.log"));
  rec.Finish();
  EXPECT_FALSE(Exists(dir + "/trace.csv.part"));
  const std::string trace = ReadFile(dir + "/trace.csv");
  // the header and three rows, each the recorder's own CSV line
  EXPECT_EQ(trace, TraceCsvHeader() + "\n" + TraceCsvLine(RowAt(0.0)) + "\n" +
                       TraceCsvLine(RowAt(0.001)) + "\n" + TraceCsvLine(RowAt(0.002)) + "\n");
  EXPECT_EQ(ReadFile(dir + "/can.log"), br::FormatCandumpLine(f, "userspace") + "\n");
  EXPECT_EQ(ReadFile(dir + "/can.log"), "(0.001001) userspace 040#07\n");
}

TEST(RunRecording, ManyRowsAndFramesComeOutInOrderThroughTheWriterThread) {
  const std::string dir = test::MakeTempDir("run-rec");
  RunRecording rec;
  ASSERT_TRUE(rec.Open(dir, true, "shm"));
  std::string want_trace = TraceCsvHeader() + "\n", want_can;
  for (int k = 0; k < 1234; ++k) {  // several batches and a partial one
    br::Frame f;
    f.id = 0x100 + static_cast<uint32_t>(k % 7);
    f.len = 2;
    f.data[0] = static_cast<uint8_t>(k);
    f.data[1] = static_cast<uint8_t>(k >> 8);
    f.t_us = 1000U * static_cast<uint64_t>(k);
    rec.Frame(f);
    rec.Row(RowAt(0.001 * k));
    want_trace += TraceCsvLine(RowAt(0.001 * k)) + "\n";
    want_can += br::FormatCandumpLine(f, "shm") + "\n";
  }
  rec.Finish();
  EXPECT_TRUE(ReadFile(dir + "/trace.csv") == want_trace);
  EXPECT_TRUE(ReadFile(dir + "/can.log") == want_can);
}

TEST(RunRecording, FlushesBothFilesEveryStatedNumberOfRows) {
  const std::string dir = test::MakeTempDir("run-rec");
  RunRecording rec;
  ASSERT_TRUE(rec.Open(dir, true, "userspace"));
  for (uint64_t i = 0; i + 1 < RunRecording::kFlushEveryRows; ++i) rec.Row(RowAt(0.0));
  EXPECT_EQ(ReadFile(dir + "/trace.csv.part"), "");  // still in the buffer
  rec.Row(RowAt(0.0));
  rec.Sync();  // the writer thread has the batch
  const std::string flushed = ReadFile(dir + "/trace.csv.part");
  EXPECT_EQ(std::count(flushed.begin(), flushed.end(), '\n'),
            static_cast<long>(RunRecording::kFlushEveryRows + 1));
  rec.RemovePartial();
}

TEST(RunRecording, RemovePartialLeavesNothingThatLooksLikeAResult) {
  const std::string dir = test::MakeTempDir("run-rec");
  RunRecording rec;
  ASSERT_TRUE(rec.Open(dir, true, "userspace"));
  rec.Row(RowAt(0.0));
  rec.RemovePartial();
  for (const char* name : {"trace.csv", "trace.csv.part", "can.log", "can.log.part"}) {
    EXPECT_FALSE(Exists(dir + "/" + name)) << name;
  }
}

TEST(RunRecording, WithoutRecordingNoFileIsWritten) {
  const std::string dir = test::MakeTempDir("run-rec");
  RunRecording rec;
  ASSERT_TRUE(rec.Open(dir, false, "userspace"));
  rec.Row(RowAt(0.0));
  rec.Finish();
  for (const char* name : {"trace.csv", "trace.csv.part", "can.log", "can.log.part"}) {
    EXPECT_FALSE(Exists(dir + "/" + name)) << name;
  }
}

TEST(RunRecording, AFolderThatCannotBeWrittenIsReported) {
  RunRecording rec;
  EXPECT_FALSE(rec.Open("/nonexistent-halemu-dir/x", true, "userspace"));
}

// ---- firmware_link ----

FirmwareLinkOptions LinkOptions(const std::string& dir) {
  FirmwareLinkOptions o;
  o.bus = "userspace";
  o.dir = dir;
  o.firmware_config = dir + "/firmware.yaml";
  o.firmware_stderr = dir + "/firmware.stderr";
  o.startup_timeout_ms = 3000;
  return o;
}

TEST(FirmwareLink, AnExplicitSocketPathLongerThanASocketAddressIsRefusedSayingWhy) {
  const std::string dir = test::MakeTempDir("run-link");
  FirmwareLinkOptions o = LinkOptions(dir);
  const std::string long_path = "/tmp/" + std::string(110, 'x') + ".sock";
  o.bus = "userspace:" + long_path;
  FirmwareLink link(o);
  try {
    link.OpenBus();
    FAIL() << "a " << long_path.size() << "-character socket path was accepted";
  } catch (const SetupError& e) {
    EXPECT_NE(e.message.find(std::to_string(long_path.size()) + " characters"),
              std::string::npos) << e.message;
    EXPECT_NE(e.message.find("at most 107"), std::string::npos) << e.message;
  }
}

TEST(FirmwareLink, TheDefaultSocketInADeepRunFolderMovesToTmpAndTheDescriptionSaysWhy) {
  std::string dir = test::MakeTempDir("run-link");
  while (dir.size() < 110) dir += "/deeper-folder";
  std::string error;
  ASSERT_TRUE(MakeDirs(dir, &error)) << error;
  FirmwareLink link(LinkOptions(dir));
  link.OpenBus();
  EXPECT_EQ(link.Interface().rfind("userspace:/tmp/halemu-bus-", 0), 0u) << link.Interface();
  EXPECT_LE(link.Interface().size() - 10, kMaxSocketPathChars);
  EXPECT_NE(link.Description().find("over the 107"), std::string::npos) << link.Description();
  link.Close();
}

TEST(FirmwareLink, AFirmwareThatEndsBeforeItsFirstFrameIsASetupErrorWithItsOutput) {
  const std::string dir = test::MakeTempDir("run-link");
  const std::string fw = dir + "/fw.sh";
  WriteFile(fw, "#!/bin/sh\necho 'no config here' >&2\nexit 3\n");
  chmod(fw.c_str(), 0755);
  FirmwareLinkOptions o = LinkOptions(dir);
  o.firmware_path = fw;
  FirmwareLink link(o);
  link.OpenBus();
  link.StartFirmware();
  EXPECT_NE(link.FirmwareArgs().find("--sync external"), std::string::npos);
  try {
    link.WaitReady([](const br::Frame&) { FAIL() << "a frame from a script"; });
    FAIL() << "the ended firmware was waited for";
  } catch (const SetupError& e) {
    EXPECT_NE(e.message.find("exit code 3"), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("no config here"), std::string::npos) << e.message;
  }
  EXPECT_FALSE(link.Alive());
}

TEST(FirmwareLink, AKilledFirmwareIsSeenDeadAndAStubbornOneIsKilledAfterTheGrace) {
  const std::string dir = test::MakeTempDir("run-link");
  const std::string fw = dir + "/fw.sh";
  // ignores SIGTERM once it has said so in `ready`: the stop must come to SIGKILL
  WriteFile(fw, "#!/bin/sh\ntrap '' TERM\ntouch " + dir + "/ready\nwhile :; do sleep 0.05; done\n");
  chmod(fw.c_str(), 0755);
  FirmwareLinkOptions o = LinkOptions(dir);
  o.firmware_path = fw;
  o.lockstep = false;
  {
    FirmwareLink link(o);
    link.OpenBus();
    link.StartFirmware();
    EXPECT_NE(link.FirmwareArgs().find("--sync internal"), std::string::npos);
    EXPECT_TRUE(link.Alive());
    for (int i = 0; i < 400 && !Exists(dir + "/ready"); ++i) usleep(5000);
    ASSERT_TRUE(Exists(dir + "/ready"));
    const std::string why = link.StopFirmware(200, false);
    EXPECT_NE(why.find("did not stop within 200 ms"), std::string::npos) << why;
    EXPECT_FALSE(link.Alive());
  }
  {
    FirmwareLink link(o);
    link.OpenBus();
    link.StartFirmware();
    ASSERT_EQ(kill(link.Child().pid(), SIGKILL), 0);
    for (int i = 0; i < 200 && link.Alive(); ++i) usleep(5000);
    EXPECT_FALSE(link.Alive());
    EXPECT_NE(link.Child().Describe().find("signal 9"), std::string::npos)
        << link.Child().Describe();
    EXPECT_EQ(link.StopFirmware(200, true), "");  // nothing left to stop
  }
}

// ---- fault_schedule ----

constexpr char kScenario[] =
    "name: units\n"
    "duration_s: 1\n"
    "seed: 3\n"
    "start: {posture: seated, settle_s: 0.2}\n";

TEST(FaultSchedule, FaultsAreCheckedBeforeTheRunAndNeedLockstep) {
  Scenario s = ParseScenario(kScenario, "units.yaml");
  try {
    FaultSchedule::Prepare({"id=S5,mode=open,target=hip_l,at_s=0.5"}, false, &s);
    FAIL() << "a fault in realtime mode was accepted";
  } catch (const SetupError& e) {
    EXPECT_NE(e.message.find("--mode lockstep"), std::string::npos) << e.message;
  }
  Scenario t = ParseScenario(kScenario, "units.yaml");
  try {
    FaultSchedule::Prepare({"id=S5,mode=sideways,target=hip_l,at_s=0.5"}, true, &t);
    FAIL() << "an unknown mode was accepted";
  } catch (const SetupError& e) {
    EXPECT_EQ(e.message.rfind("bad fault: ", 0), 0u) << e.message;
    EXPECT_NE(e.message.find("--fault 1"), std::string::npos) << e.message;
  }
  Scenario u = ParseScenario(kScenario, "units.yaml");
  FaultSchedule::Prepare({"id=S5,mode=open,target=hip_l,at_s=0.5"}, true, &u);
  EXPECT_EQ(u.faults.size(), 1u);
}

// A leg's torque command with alive counter `counter` (the units drop a repeated counter).
br::Frame Command(int side, uint8_t counter = 0) {
  br::TorqueCommand c;
  c.alive_counter = counter;
  c.torque_Nm[0] = 1.0f;
  c.enable[0] = true;
  br::Payload p;
  EXPECT_EQ(br::PackTorqueCommand(side, c, &p), br::PackStatus::kOk);
  return br::ToFrame(p, br::BusProfile{});
}

TEST(FaultSchedule, WithoutFaultsACommandReachesItsLegsUnits) {
  Scenario s = ParseScenario(kScenario, "units.yaml");
  FaultSchedule::Prepare({}, true, &s);
  Plant plant(s, "bullet");
  FaultSchedule faults;
  faults.Install(s, 1000000, &plant);
  EXPECT_FALSE(faults.Active());
  EXPECT_EQ(faults.ToJson(), json::Json::array());
  TorqueCommandReceiver commands;
  commands.Reset();
  faults.DeliverCommand(Command(0), 0, &commands, &plant);
  faults.DeliverCommand(Command(1), 0, &commands, &plant);
  EXPECT_EQ(commands.Stats(0).accepted, 1u);
  EXPECT_EQ(commands.Stats(1).accepted, 1u);
}

TEST(FaultSchedule, B10OnTheLeftCommandsKeepsThemFromTheLeftUnitsOnlyFromItsOnset) {
  Scenario s = ParseScenario(kScenario, "units.yaml");
  FaultSchedule::Prepare({"id=B10,target=cmd_l,at_s=0.5"}, true, &s);
  Plant plant(s, "bullet");
  FaultSchedule faults;
  faults.Install(s, 1000000, &plant);
  ASSERT_TRUE(faults.Active());
  br::BusTimingModel model(br::BusProfile{});
  TorqueCommandReceiver commands;
  commands.Reset();
  // before the onset: both legs' commands arrive
  faults.Update(400000, -1, &plant, &model, &commands);
  faults.DeliverCommand(Command(0), 400000, &commands, &plant);
  faults.DeliverCommand(Command(1), 400000, &commands, &plant);
  EXPECT_EQ(commands.Stats(0).accepted, 1u);
  EXPECT_EQ(commands.Stats(1).accepted, 1u);
  // from it on: the left leg's are lost on the bus, the right leg's still arrive
  faults.Update(500000, -1, &plant, &model, &commands);
  faults.DeliverCommand(Command(0, 1), 500000, &commands, &plant);
  faults.DeliverCommand(Command(1, 1), 500000, &commands, &plant);
  EXPECT_EQ(commands.Stats(0).accepted, 1u);
  EXPECT_EQ(commands.Stats(1).accepted, 2u);
  const json::Json records = faults.ToJson();
  ASSERT_EQ(records.size(), 1u) << records.dump();
  EXPECT_EQ(records[0].at("id"), "B10") << records.dump();
  EXPECT_EQ(records[0].at("applied"), true) << records.dump();
}

// ---- cpu_placement ----

TEST(CpuPlacement, ParsesTheFourFormsAndRefusesTheRestNamingTheAllowedOnes) {
  CpuPlacement p;
  std::string error;
  ASSERT_TRUE(ParseCpuPlacement("auto", &p, &error)) << error;
  EXPECT_EQ(p.kind, CpuPlacement::Kind::kAuto);
  EXPECT_EQ(Describe(p), "auto");
  ASSERT_TRUE(ParseCpuPlacement("none", &p, &error)) << error;
  EXPECT_EQ(p.kind, CpuPlacement::Kind::kNone);
  ASSERT_TRUE(ParseCpuPlacement("same", &p, &error)) << error;
  EXPECT_EQ(p.kind, CpuPlacement::Kind::kSame);
  EXPECT_EQ(Describe(p), "same");
  for (const char* bad :
       {"both", "same:x", "split:1", "split:0,0", "same:4095", "none:1", "auto:1"}) {
    EXPECT_FALSE(ParseCpuPlacement(bad, &p, &error)) << bad;
    EXPECT_NE(error.find("allowed: auto | none | same[:CPU] | split[:CPU,CPU]"), std::string::npos)
        << error;
  }
}

TEST(CpuPlacement, SamePinsThisThreadAndTheChildToOneCpu) {
  cpu_set_t before;
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  const pid_t child = fork();
  if (child == 0) {
    pause();
    _exit(0);
  }
  CpuPlacement p;
  std::string error;
  ASSERT_TRUE(ParseCpuPlacement("same", &p, &error)) << error;
  ASSERT_TRUE(ApplyCpuPlacement(p, child, &error)) << error;
  cpu_set_t mine, theirs;
  ASSERT_EQ(sched_getaffinity(0, sizeof mine, &mine), 0);
  ASSERT_EQ(sched_getaffinity(child, sizeof theirs, &theirs), 0);
  // one CPU, the same for both, one this process was allowed
  EXPECT_EQ(CPU_COUNT(&mine), 1);
  EXPECT_EQ(CPU_COUNT(&theirs), 1);
  EXPECT_TRUE(CPU_EQUAL(&mine, &theirs));
  cpu_set_t both;
  CPU_AND(&both, &mine, &before);
  EXPECT_EQ(CPU_COUNT(&both), 1);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_EQ(sched_setaffinity(0, sizeof before, &before), 0);  // as it was
}

// ---- child_process: waits woken by the end itself ----

TEST(ChildProcessWait, WaitEndAndWaitForAnyEndReturnWhenTheChildEndsNotAtTheTimeout) {
  const std::string log = ::testing::TempDir() + "/child_wait.log";
  ChildProcess quick, slow;
  std::string error;
  ASSERT_TRUE(quick.Start("/bin/sh", {"-c", "exit 3"}, log, &error)) << error;
  ASSERT_TRUE(slow.Start("/bin/sh", {"-c", "sleep 30"}, log, &error)) << error;
  const auto t0 = std::chrono::steady_clock::now();
  // WHEN waiting up to 20 s for either: it returns on the quick one's end
  WaitForAnyEnd({slow.pid(), quick.pid()}, 20000);
  ASSERT_TRUE(quick.WaitEnd(20000));
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(waited_s, 10.0);  // not the 20 s timeout (a loaded machine may take seconds)
  EXPECT_EQ(quick.ExitCode(), 3);
  // a child still running: WaitEnd times out and says so
  EXPECT_FALSE(slow.WaitEnd(50));
  EXPECT_TRUE(slow.Stop(20000));  // sh ends on SIGTERM: a stop within the grace period
  EXPECT_EQ(slow.Signal(), SIGTERM);
}

}  // namespace
}  // namespace halemu::emu::run
