// SPDX-License-Identifier: MIT
// `halemu run --cpu auto`: the placement chosen from /proc/stat samples (placement_choice),
// fed synthetic loads: an idle machine, another user on the second core, another lockstep
// run on the first, a half-busy core, runnable tasks, one CPU, no measurement.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "placement_choice.hpp"

namespace halemu::emu::run {
namespace {

// /proc/stat with one line per CPU: {busy ticks, idle ticks} (busy as user time)
std::string ProcStat(const std::vector<std::pair<uint64_t, uint64_t>>& cpus, int running) {
  uint64_t busy = 0, idle = 0;
  for (const auto& c : cpus) {
    busy += c.first;
    idle += c.second;
  }
  std::string text = "cpu  " + std::to_string(busy) + " 0 0 " + std::to_string(idle) +
                     " 0 0 0 0 0 0\n";
  for (size_t i = 0; i < cpus.size(); ++i) {
    text += "cpu" + std::to_string(i) + " " + std::to_string(cpus[i].first) + " 0 0 " +
            std::to_string(cpus[i].second) + " 0 0 0 0 0 0\n";
  }
  text += "intr 1 2 3\nctxt 99\nprocs_running " + std::to_string(running) +
          "\nprocs_blocked 0\n";
  return text;
}

// a window of `ticks` per CPU (USER_HZ 100) with `busy[i]` of them busy on CPU i; this
// process ran `self_s` of CPU on `current`
PlacementInputs Window(const std::vector<uint64_t>& busy, uint64_t ticks, double self_s,
                       int current, int running_after = 1) {
  std::vector<std::pair<uint64_t, uint64_t>> a, b;
  PlacementInputs in;
  for (size_t i = 0; i < busy.size(); ++i) {
    a.emplace_back(1000, 5000);
    b.emplace_back(1000 + busy[i], 5000 + ticks - busy[i]);
    in.allowed.push_back(static_cast<int>(i));
  }
  in.before = ParseProcStat(ProcStat(a, 1));
  in.after = ParseProcStat(ProcStat(b, running_after));
  in.current_cpu = current;
  in.self_cpu_s = self_s;
  in.ticks_per_s = 100;
  return in;
}

TEST(PlacementChoice, ProcStatGivesEachCpusIdleAndIowaitAgainstItsTotalWithoutGuestTime) {
  const CpuSample s = ParseProcStat(
      "cpu  10 20 30 40 50 60 70 80 90 100\n"
      "cpu0 1 2 3 4 5 6 7 8 9 10\n"
      "cpu1 100 0 0 300 0 0 0 0\n"
      "cpu 1 2\n"  // the aggregate line's form without a number: not a CPU
      "intr 5\nprocs_running 3\nprocs_blocked 1\n");
  ASSERT_TRUE(s.ok);
  ASSERT_EQ(s.cpus.size(), 2U);
  EXPECT_EQ(s.cpus[0].cpu, 0);
  EXPECT_EQ(s.cpus[0].idle, 4U + 5U);
  // user nice system idle iowait irq softirq steal; guest (9) and guest_nice (10) are already
  // counted in user and nice
  EXPECT_EQ(s.cpus[0].total, 1U + 2 + 3 + 4 + 5 + 6 + 7 + 8);
  EXPECT_EQ(s.cpus[1].idle, 300U);
  EXPECT_EQ(s.cpus[1].total, 400U);
  EXPECT_EQ(s.procs_running, 3);
  EXPECT_FALSE(ParseProcStat("").ok);
  EXPECT_FALSE(ParseProcStat("cpu  1 2 3 4\nintr 1\n").ok);
}

TEST(PlacementChoice, AnIdleSecondCoreGetsTheFirmwareAndBothReceiversSpin) {
  // GIVEN a 100 ms setup in which only halemu ran (on CPU 0, 0.1 s of CPU)
  const PlacementInputs in = Window({10, 0}, 10, 0.1, 0);
  // WHEN auto chooses
  const PlacementChoice c = ChoosePlacement(in, 50);
  // THEN halemu stays on its CPU, the firmware gets the idle one, the receivers spin
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSplit);
  EXPECT_EQ(c.placement.emulator_cpu, 0);
  EXPECT_EQ(c.placement.firmware_cpu, 1);
  EXPECT_EQ(c.spin_us, 50);
  EXPECT_DOUBLE_EQ(c.window_s, 0.1);
  EXPECT_DOUBLE_EQ(c.second_cpu_free, 1.0);
  EXPECT_EQ(Describe(c.placement), "split:0,1");
  EXPECT_NE(c.reason.find("auto: split"), std::string::npos) << c.reason;
}

TEST(PlacementChoice, AnotherUserOnTheSecondCoreKeepsBothProcessesOnOneCoreWithoutSpin) {
  // GIVEN halemu's setup on CPU 0 and someone else's process busy all the time on CPU 1
  const PlacementChoice c = ChoosePlacement(Window({10, 10}, 10, 0.1, 0), 50);
  // THEN same, on halemu's CPU, a futex wait (no spin)
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_EQ(c.placement.emulator_cpu, 0);
  EXPECT_EQ(c.placement.firmware_cpu, 0);
  EXPECT_EQ(c.spin_us, 0);
  EXPECT_NE(c.reason.find("no second free core"), std::string::npos) << c.reason;
}

TEST(PlacementChoice, ARunStartingBesideAnotherLockstepRunTakesTheOtherCoreNotTheBusyOne) {
  // GIVEN another run's lockstep pair busy on CPU 0 all the window, and this halemu's setup
  // on CPU 1
  const PlacementChoice c = ChoosePlacement(Window({10, 10}, 10, 0.1, 1), 50);
  // THEN same on CPU 1: the two pairs on two cores
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_EQ(c.placement.emulator_cpu, 1);
  EXPECT_EQ(c.spin_us, 0);
  // and the same started on CPU 0 while CPU 1 is the busy one: it stays on CPU 0
  EXPECT_EQ(ChoosePlacement(Window({10, 10}, 10, 0.1, 0), 50).placement.emulator_cpu, 0);
}

TEST(PlacementChoice, AHalfBusySecondCoreIsNotFreeEnoughForASpinningFirmware) {
  // GIVEN others using 40 % of CPU 1 (idle share 0.6 < kSplitMinIdleShare)
  const PlacementChoice c = ChoosePlacement(Window({20, 8}, 20, 0.2, 0), 50);
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_NEAR(c.second_cpu_free, 0.6, 1e-12);
  // and at 20 % (idle 0.8 >= 0.75) it is
  const PlacementChoice d = ChoosePlacement(Window({20, 4}, 20, 0.2, 0), 50);
  EXPECT_EQ(d.placement.kind, CpuPlacement::Kind::kSplit);
  EXPECT_NEAR(d.second_cpu_free, 0.8, 1e-12);
}

TEST(PlacementChoice, HalemusOwnCoreBusyWithSomeoneElseAsWellMeansNoSplit) {
  // GIVEN CPU 1 idle but halemu's CPU 0 shared: busy 10 of 10 ticks of which halemu only 0.05 s
  const PlacementChoice c = ChoosePlacement(Window({10, 0}, 10, 0.05, 0), 50);
  // THEN the most idle CPU (1) gets halemu, CPU 0 (idle share 0.5 with halemu's own) is not
  // free enough for the firmware: same on CPU 1
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_EQ(c.placement.emulator_cpu, 1);
}

TEST(PlacementChoice, TasksRunnableAtTheWindowsEndKeepTheFirmwareOnHalemusCore) {
  // GIVEN an idle window, but three tasks runnable (halemu and two others) at its end on 2 CPUs
  const PlacementChoice c = ChoosePlacement(Window({10, 0}, 10, 0.1, 0, 3), 50);
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_NE(c.reason.find("runnable"), std::string::npos) << c.reason;
  // with only halemu runnable: split
  EXPECT_EQ(ChoosePlacement(Window({10, 0}, 10, 0.1, 0, 1), 50).placement.kind,
            CpuPlacement::Kind::kSplit);
}

TEST(PlacementChoice, OnFourCpusThePairGoesToTheTwoIdlestOnes) {
  // GIVEN CPUs 0 and 2 busy with others, halemu's setup on CPU 3, CPU 1 idle
  const PlacementChoice c = ChoosePlacement(Window({10, 0, 10, 10}, 10, 0.1, 3), 50);
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSplit);
  EXPECT_EQ(c.placement.emulator_cpu, 3);
  EXPECT_EQ(c.placement.firmware_cpu, 1);
}

TEST(PlacementChoice, OneCpuAShortWindowOrNoProcStatChooseSameWithoutSpin) {
  PlacementInputs one = Window({10}, 10, 0.1, 0);
  PlacementChoice c = ChoosePlacement(one, 50);
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_EQ(c.placement.emulator_cpu, 0);
  EXPECT_NE(c.reason.find("one CPU"), std::string::npos) << c.reason;
  // a window of one tick (10 ms < kMinWindowS) says nothing
  c = ChoosePlacement(Window({1, 0}, 1, 0.01, 1), 50);
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_EQ(c.placement.emulator_cpu, 1);
  EXPECT_EQ(c.window_s, 0.0);
  EXPECT_NE(c.reason.find("no measurement"), std::string::npos) << c.reason;
  // /proc/stat unreadable
  PlacementInputs none = Window({10, 0}, 10, 0.1, 1);
  none.after = CpuSample{};
  c = ChoosePlacement(none, 50);
  EXPECT_EQ(c.placement.kind, CpuPlacement::Kind::kSame);
  EXPECT_EQ(c.spin_us, 0);
  EXPECT_NE(c.reason.find("not readable"), std::string::npos) << c.reason;
}

}  // namespace
}  // namespace halemu::emu::run
