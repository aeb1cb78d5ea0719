// SPDX-License-Identifier: MIT
// The fault injector: each injector changes exactly what the firmware reads (the device's
// sample before encoding, the unit's torque, the wearer's forces), starts on its trigger,
// ends after its duration; through a real Plant the truth keeps the real values.
#include "halemu/emu/fault_injector.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "halemu/emu/plant.hpp"

namespace halemu::emu {
namespace {

constexpr double kDeg = M_PI / 180.0;

Scenario WithFaults(const std::string& faults, const std::string& extra = "") {
  return ParseScenario(extra + "faults:\n" + faults, "w.yaml");
}

PowerUnitMeasurement Sample(uint64_t t_us, uint16_t counts = 2500) {
  PowerUnitMeasurement m;
  m.t_us = t_us;
  m.seq = 1;
  m.pot_counts = counts;
  m.current_A = 1.0;
  m.torque_estimate_Nm = 6.0;
  return m;
}

TEST(FaultInjector, NothingChangesBeforeTheTrigger) {
  FaultInjector inj(WithFaults("  - {id: S5, mode: open, target: knee_l, at_s: 1.0}\n"), 1,
                    1000000);
  PlantTruth truth;
  inj.Update(999000, truth, 0);
  PowerUnitMeasurement m = Sample(999000);
  EXPECT_TRUE(inj.OnPowerUnitSample(1, &m));
  EXPECT_EQ(m.pot_counts, 2500);
  inj.Update(1000000, truth, 0);
  m = Sample(1000000);
  EXPECT_TRUE(inj.OnPowerUnitSample(1, &m));
  EXPECT_EQ(m.pot_counts, 0);  // open: 0 counts
  // only its own unit
  PowerUnitMeasurement other = Sample(1000000);
  EXPECT_TRUE(inj.OnPowerUnitSample(4, &other));
  EXPECT_EQ(other.pot_counts, 2500);
  ASSERT_TRUE(inj.Records()[0].started);
  EXPECT_EQ(inj.Records()[0].applied_us, 1000000U);
}

TEST(FaultInjector, PotFaultsShiftTheCountsByTheirCalibration) {
  FaultInjector inj(WithFaults("  - {id: S2, target: hip_r, offset_deg: 10}\n"
                               "  - {id: S3, target: ankle_l, rate_deg_per_s: 2}\n"
                               "  - {id: S1, target: knee_r}\n"),
                    1, 1000000);
  PlantTruth truth;
  inj.Update(0, truth, 0);
  // offset: 10 deg / 1.449e-3 rad per count = 120.5 counts -> 120 or 121 after rounding
  PowerUnitMeasurement m = Sample(5000);
  inj.OnPowerUnitSample(3, &m);
  EXPECT_NEAR(m.pot_counts - 2500, 10 * kDeg / kPotRadPerCount, 0.5);
  // drift: 2 deg/s for 3 s = 6 deg
  m = Sample(3000000);
  inj.OnPowerUnitSample(2, &m);
  EXPECT_NEAR(m.pot_counts - 2500, 6 * kDeg / kPotRadPerCount, 0.5);
  // stuck: the first faulted sample's value from then on
  m = Sample(1000, 2100);
  inj.OnPowerUnitSample(4, &m);
  m = Sample(2000, 2300);
  inj.OnPowerUnitSample(4, &m);
  EXPECT_EQ(m.pot_counts, 2100);
}

TEST(FaultInjector, ADroppedSampleLeavesTheNodeSilent) {
  FaultInjector inj(WithFaults("  - {id: S5, mode: slow, target: hip_l, period_ms: 10}\n"
                               "  - {id: S8, target: shoe_r}\n"
                               "  - {id: S9, mode: dropout, target: accel, duration_s: 0.5}\n"),
                    1, 1000000);
  PlantTruth truth;
  inj.Update(0, truth, 0);
  int passed = 0;
  for (uint64_t t = 0; t < 100000; t += 1000) {
    PowerUnitMeasurement m = Sample(t);
    passed += inj.OnPowerUnitSample(0, &m) ? 1 : 0;
  }
  EXPECT_EQ(passed, 10);  // one sample per 10 ms
  ShoeMeasurement shoe;
  EXPECT_FALSE(inj.OnShoeSample(1, &shoe));
  EXPECT_TRUE(inj.OnShoeSample(0, &shoe));
  AccelMeasurement a;
  EXPECT_FALSE(inj.OnAccelSample(&a));
  // the dropout ends after its duration
  inj.Update(500000, truth, 0);
  a.t_us = 500000;
  EXPECT_TRUE(inj.OnAccelSample(&a));
  EXPECT_TRUE(inj.Records()[2].ended);
}

TEST(FaultInjector, ShoeAndAccelerometerFaultsChangeOnlyTheirChannels) {
  FaultInjector inj(WithFaults("  - {id: S6, mode: saturated, target: shoe_l, pad: ball}\n"
                               "  - {id: S7, target: shoe_r, offset_N: 50}\n"
                               "  - {id: S9, mode: bias, target: accel, bias_g: 0.2}\n"),
                    1, 1000000);
  PlantTruth truth;
  inj.Update(0, truth, 0);
  ShoeMeasurement l;
  l.frf_N = {10.0, 20.0, 30.0};
  inj.OnShoeSample(0, &l);
  EXPECT_EQ(l.frf_N[0], 10.0);
  EXPECT_EQ(l.frf_N[1], 1000.0);
  EXPECT_EQ(l.frf_N[2], 30.0);
  ShoeMeasurement r;
  r.frf_N = {10.0, 20.0, 980.0};
  inj.OnShoeSample(1, &r);
  EXPECT_EQ(r.frf_N[0], 60.0);
  EXPECT_EQ(r.frf_N[1], 70.0);
  EXPECT_EQ(r.frf_N[2], 1000.0);  // saturates at full scale
  AccelMeasurement a;
  a.specific_force_mps2 = {0.0, 0.0, 9.81};
  inj.OnAccelSample(&a);
  EXPECT_NEAR(a.specific_force_mps2[0], 0.2 * 9.80665, 1e-12);
  EXPECT_EQ(a.specific_force_mps2[2], 9.81);
}

TEST(FaultInjector, ActuatorFaultsActOnTheTorqueAndWhatTheUnitReports) {
  FaultInjector inj(WithFaults("  - {id: A1, target: knee_l}\n"
                               "  - {id: A3, target: hip_r, fraction: 0.25}\n"
                               "  - {id: A6, target: ankle_r, derate: 0.5}\n"),
                    1, 1000000);
  PlantTruth truth;
  inj.Update(0, truth, 0);
  // runaway: the rating (knee 60 N m) while enabled; a disable (safe torque off) cuts it
  PowerUnitCommand on{5.0, true};
  inj.OnCommand(1, 0, &on);
  double tau = 5.0;
  inj.OnUnitTorque(1, 0, &tau);
  EXPECT_DOUBLE_EQ(tau, 60.0);
  PowerUnitMeasurement m = Sample(0);
  inj.OnPowerUnitSample(1, &m);
  EXPECT_DOUBLE_EQ(m.current_A, 10.0);  // 60 N m / 6 N m/A
  PowerUnitCommand off{0.0, false};
  inj.OnCommand(1, 0, &off);
  tau = 0.1;
  inj.OnUnitTorque(1, 0, &tau);
  EXPECT_DOUBLE_EQ(tau, 0.1);
  // loss of torque: the joint torque and the current
  tau = 20.0;
  inj.OnUnitTorque(3, 0, &tau);
  EXPECT_DOUBLE_EQ(tau, 5.0);
  m = Sample(0);
  inj.OnPowerUnitSample(3, &m);
  EXPECT_DOUBLE_EQ(m.current_A, 0.25);
  // over-temperature: status 3
  m = Sample(0);
  inj.OnPowerUnitSample(5, &m);
  EXPECT_EQ(m.fault, PowerUnitFault::kOverTemperature);
}

TEST(FaultInjector, ARebootedUnitIsSilentThenWaitsForAnEnableEdge) {
  FaultInjector inj(WithFaults("  - {id: A5, target: hip_l, at_s: 0.1, boot_ms: 50}\n"), 1,
                    1000000);
  PlantTruth truth;
  inj.Update(100000, truth, 2);
  PowerUnitCommand c{10.0, true};
  EXPECT_FALSE(inj.OnCommand(0, 120000, &c));  // booting: nobody listens
  // ... and the unit is in its power-on state (its watchdog and safe state do not run)
  EXPECT_FALSE(inj.UnitPowered(0, 120000));
  EXPECT_TRUE(inj.UnitPowered(1, 120000));
  double tau = 10.0;
  inj.OnUnitTorque(0, 120000, &tau);
  EXPECT_EQ(tau, 0.0);
  PowerUnitMeasurement m = Sample(120000);
  EXPECT_FALSE(inj.OnPowerUnitSample(0, &m));
  // booted: an enable is refused until the drive has seen a disable
  inj.Update(150000, truth, 2);
  c = {10.0, true};
  EXPECT_TRUE(inj.OnCommand(0, 150000, &c));
  EXPECT_FALSE(c.enable);
  EXPECT_TRUE(inj.UnitPowered(0, 150000));
  PowerUnitCommand d{0.0, false};
  inj.OnCommand(0, 151000, &d);
  c = {10.0, true};
  inj.OnCommand(0, 152000, &c);
  EXPECT_TRUE(c.enable);
}

TEST(FaultInjector, StateTriggersWaitForThePhaseOrTheJoint) {
  FaultInjector inj(WithFaults("  - {id: W3, on_phase: 1, after_s: 0.4, duration_s: 1}\n"
                               "  - {id: W2, target: knees, joint: knee_l, below_deg: 30, "
                               "torque_Nm: -20}\n"),
                    1, 1000000);
  PlantTruth truth;
  truth.q_rad[1] = 90 * kDeg;
  inj.Update(1000000, truth, 0);
  EXPECT_FALSE(inj.EstopPressed());
  inj.Update(2000000, truth, 1);  // phase 1 shown: armed
  inj.Update(2399000, truth, 1);
  EXPECT_FALSE(inj.EstopPressed());
  inj.Update(2400000, truth, 1);
  EXPECT_TRUE(inj.EstopPressed());
  inj.Update(3400000, truth, 2);
  EXPECT_FALSE(inj.EstopPressed());  // its duration is over
  double spasm = 0.0;
  inj.OnWearerTorque(4, 3400000, &spasm);
  EXPECT_EQ(spasm, 0.0);
  truth.q_rad[1] = 29 * kDeg;
  inj.Update(3500000, truth, 2);
  inj.OnWearerTorque(4, 3500000, &spasm);
  EXPECT_EQ(spasm, -20.0);
  spasm = 0.0;
  inj.OnWearerTorque(1, 3500000, &spasm);
  EXPECT_EQ(spasm, -20.0);  // both knees
}

TEST(FaultInjector, BusFaultsBecomeRulesOnTheNodesFrames) {
  FaultInjector inj(WithFaults("  - {id: B2, target: shoe_l, at_s: 0.5}\n"
                               "  - {id: B10, target: cmd_r}\n"),
                    1, 1000000);
  PlantTruth truth;
  inj.Update(0, truth, 0);
  // the command rule is on at once, the shoe's (frame and heartbeat) from 0.5 s
  EXPECT_TRUE(inj.CommandBus().AnyActive());
  EXPECT_FALSE(inj.DeviceBus().AnyActive());
  inj.Update(500000, truth, 0);
  ASSERT_EQ(inj.DeviceRules(0).size(), 2U);
  for (int r : inj.DeviceRules(0)) EXPECT_TRUE(inj.DeviceBus().Active(r));
}

TEST(FaultInjector, ThroughThePlantTheSampleChangesAndTheTruthDoesNot) {
  // two plants from one seed, without firmware commands: identical physics, so the faulted
  // unit's counts differ by exactly the offset and nothing else differs
  const std::string base = "duration_s: 1\nstart: {posture: seated}\n";
  const Scenario nominal = ParseScenario(base, "w.yaml");
  const Scenario faulted =
      ParseScenario(base + "faults:\n  - {id: S2, target: knee_l, offset_deg: 12}\n", "w.yaml");
  Plant a(nominal, "bullet");
  Plant b(faulted, "bullet");
  FaultInjector inj(faulted, faulted.seed, 1000000);
  b.SetDeviceHooks(&inj);
  inj.Update(0, b.Truth(), 0);
  for (int k = 0; k < 50; ++k) {
    a.Advance();
    b.Advance();
  }
  const auto& ma = a.Measurements().power_units;
  const auto& mb = b.Measurements().power_units;
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(a.Truth().q_rad[static_cast<size_t>(i)], b.Truth().q_rad[static_cast<size_t>(i)]);
    if (i == 1) {
      EXPECT_NEAR(mb[1].pot_counts - ma[1].pot_counts, 12 * kDeg / kPotRadPerCount, 1.0);
    } else {
      EXPECT_EQ(mb[static_cast<size_t>(i)].pot_counts, ma[static_cast<size_t>(i)].pot_counts);
    }
  }
}

// The faults that grow with time, through a real Plant: the hooks must see each sample's
// time. They saw t = 0 (the channel stamped the sample only after the hooks), so an S3 drift
// and an S7 drift never grew and a rebooted unit (A5) never came back.
TEST(FaultInjector, ThroughThePlantDriftsGrowWithTheSampleTime) {
  const std::string base = "duration_s: 1\nstart: {posture: seated}\n";
  const Scenario nominal = ParseScenario(base, "w.yaml");
  const Scenario faulted = ParseScenario(
      base + "faults:\n  - {id: S3, target: knee_l, rate_deg_per_s: 5}\n"
             "  - {id: S7, target: shoe_r, offset_N: 0, drift_N_per_s: 100}\n",
      "w.yaml");
  Plant a(nominal, "bullet");
  Plant b(faulted, "bullet");
  FaultInjector inj(faulted, faulted.seed, 1000000);
  b.SetDeviceHooks(&inj);
  inj.Update(0, b.Truth(), 0);
  for (int k = 0; k < 400; ++k) {
    a.Advance();
    b.Advance();
  }
  // the latest delivered samples, taken at t (the fault applied at 0): 5 deg/s x t, and
  // 100 N/s x t on each pad of the right shoe (hand calculation from the sample's own time)
  const PowerUnitMeasurement& ua = a.Measurements().power_units[1];
  const PowerUnitMeasurement& ub = b.Measurements().power_units[1];
  ASSERT_EQ(ua.t_us, ub.t_us);
  ASSERT_GT(ub.t_us, 300000U);
  const double t_s = static_cast<double>(ub.t_us) * 1e-6;
  EXPECT_NEAR(ub.pot_counts - ua.pot_counts, 5 * kDeg * t_s / kPotRadPerCount, 1.0);
  const ShoeMeasurement& sa = a.Measurements().shoes[1];
  const ShoeMeasurement& sb = b.Measurements().shoes[1];
  const double shoe_t_s = static_cast<double>(sb.t_us) * 1e-6;
  ASSERT_GT(shoe_t_s, 0.3);
  for (size_t p = 0; p < 3; ++p) {
    if (sa.frf_N[p] + 100.0 * shoe_t_s < 990.0) {
      EXPECT_NEAR(sb.frf_N[p] - sa.frf_N[p], 100.0 * shoe_t_s, 2.0) << "pad " << p;
    }
  }
}

// A rebooted unit (A5, boot 50 ms) through the Plant: silent for its boot time, then its
// samples are delivered again.
TEST(FaultInjector, ThroughThePlantARebootedUnitReportsAgainAfterItsBootTime) {
  const Scenario faulted = ParseScenario(
      "duration_s: 1\nstart: {posture: seated}\nfaults:\n"
      "  - {id: A5, target: hip_l, at_s: 0.1, boot_ms: 50}\n",
      "w.yaml");
  Plant b(faulted, "bullet");
  FaultInjector inj(faulted, faulted.seed, 1000000);
  b.SetDeviceHooks(&inj);
  uint32_t seq_at_120ms = 0;
  for (int k = 0; k < 300; ++k) {
    inj.Update(b.TimeUs(), b.Truth(), 0);
    b.Advance();
    if (b.TimeUs() == 120000) seq_at_120ms = b.Measurements().power_units[0].seq;
  }
  ASSERT_GT(seq_at_120ms, 0U);
  // rebooting from 0.1 s to 0.15 s: no new sample then; by 0.3 s many again
  EXPECT_GT(b.Measurements().power_units[0].seq, seq_at_120ms + 100);
}

TEST(FaultInjector, ThroughThePlantASpasmIsTheWearersTorqueAndALeanBackHisArms) {
  const Scenario sc = ParseScenario(
      "duration_s: 1\nstart: {posture: seated}\nfaults:\n"
      "  - {id: W2, target: knee_r, torque_Nm: -25}\n  - {id: W1, force_N: 120}\n",
      "w.yaml");
  Plant plant(sc, "bullet");
  FaultInjector inj(sc, sc.seed, 1000000);
  plant.SetDeviceHooks(&inj);
  inj.Update(0, plant.Truth(), 0);
  plant.Advance();
  // the right knee carries the spasm, the left none
  EXPECT_DOUBLE_EQ(plant.Truth().passive[4].spasm_Nm, -25.0);
  EXPECT_DOUBLE_EQ(plant.Truth().passive[1].spasm_Nm, 0.0);
  // the bars push him back by the fault's force on top of what he does himself
  Plant reference(ParseScenario("duration_s: 1\nstart: {posture: seated}\n", "w.yaml"), "bullet");
  reference.Advance();
  EXPECT_NEAR(plant.Truth().arms.force_x_N - reference.Truth().arms.force_x_N, -120.0, 1e-9);
}

TEST(FaultInjector, TheChairFaultChangesTheWorldBeforeTheRun) {
  Scenario s = ParseScenario(
      "start: {posture: standing}\nfaults:\n  - {id: W5, mode: moved, dx_m: -0.2}\n", "w.yaml");
  const double edge = s.chair.front_edge_x_m;
  EXPECT_TRUE(FaultInjector::ApplyWorldFaults(&s));
  EXPECT_NEAR(s.chair.front_edge_x_m, edge - 0.2, 1e-12);
}

TEST(FaultInjector, AMissingChairIsRemovedAndTheRunStillStarts) {
  // W5 missing takes the chair away before the run; the injector is then built on that
  // world (phases.yaml: the run exited 2, "the scenario has no chair", before the fix)
  Scenario s = ParseScenario(
      "start: {posture: standing}\nfaults:\n  - {id: W5, mode: missing}\n", "w.yaml");
  ASSERT_TRUE(s.chair.present);
  EXPECT_TRUE(FaultInjector::ApplyWorldFaults(&s));
  EXPECT_FALSE(s.chair.present);
  EXPECT_NO_THROW(FaultInjector(s, 1, 1000000));
}

TEST(FaultExpectation, AnEstopPressReachesTheBusAtMost5msLate) {
  // the panel sends a press at once but at least 5 ms after its previous frame
  // (protocol.md, ESTOP_STATUS): 5 ms + the period it is latched in, + 2 periods for the
  // emergency frame
  const Scenario sc = ParseScenario("duration_s: 1\n", "w.yaml");
  FaultRecord r;
  r.started = true;
  r.phase_at_onset = 1;
  r.spec = ParseFaultArgument("id=W3", "x");
  const FaultExpectation e = ExpectedReaction(r, sc, 84.0);
  EXPECT_EQ(e.bits, 1U << 0);
  EXPECT_NEAR(e.limit_s, 0.005 + 0.001 + 0.002, 1e-12);
}

TEST(FaultExpectation, DetectionLimitsFollowSafetyMd) {
  const Scenario sc = ParseScenario("duration_s: 1\n", "w.yaml");
  FaultRecord r;
  r.started = true;
  r.phase_at_onset = 0;
  r.spec = ParseFaultArgument("id=S5,mode=open,target=knee_l", "x");
  // bit 3 in 2 periods (+ 2 periods for the emergency frame)
  FaultExpectation e = ExpectedReaction(r, sc, 84.0);
  EXPECT_EQ(e.bits, 1U << 3);
  EXPECT_NEAR(e.limit_s, 0.004, 1e-12);
  // a shoe's timeout: 10 ms + 1 period (+ 2)
  r.spec = ParseFaultArgument("id=B2,target=shoe_r", "x");
  e = ExpectedReaction(r, sc, 84.0);
  EXPECT_EQ(e.bits, 1U << 8);
  EXPECT_NEAR(e.limit_s, 0.013, 1e-12);
  // a loss shorter than the unit timeout is tolerated: nothing required
  r.spec = ParseFaultArgument("id=B1,target=hip_l,count=2", "x");
  EXPECT_EQ(ExpectedReaction(r, sc, 84.0).bits, 0U);
  // a stuck pot seated is invisible (safety.md's known limit)
  r.spec = ParseFaultArgument("id=S1,target=hip_l", "x");
  EXPECT_EQ(ExpectedReaction(r, sc, 84.0).bits, 0U);
  // a drift on his feet: the catalogue's "flagged before 5 deg error", 5 deg at 5 deg/s = 1 s
  // (+ 2 periods), the pot-chain bit 22 among those accepted
  r.phase_at_onset = 2;
  r.spec = ParseFaultArgument("id=S3,target=hip_l,rate_deg_per_s=5", "x");
  e = ExpectedReaction(r, sc, 84.0);
  EXPECT_NE(e.bits & (1U << 22), 0U);
  EXPECT_NEAR(e.limit_s, 1.002, 1e-9);
  // a heel pad stuck at 0 while carrying 200 N: a 200 N step out of the pad sum, seen once
  // the lagged sum is 8 % m g off (10 % allowed), as S7's offset: tau ln(200 / (200 - 0.1 m g))
  // + 0.3 s (+ 2 periods); m g = 84 x 9.81 = 824.04 N, tau 0.5 s: 0.5 ln(200 / 117.596) + 0.302
  r.spec = ParseFaultArgument("id=S6,mode=zero,target=shoe_l,pad=heel", "x");
  const double tau = sc.devices.shoes[0].airbag.time_constant_s;
  ASSERT_NEAR(tau, 0.5, 1e-12);
  r.pad_load_at_onset_N[2] = 200.0;
  e = ExpectedReaction(r, sc, 84.0);
  EXPECT_EQ(e.bits, 1U << 10);
  EXPECT_NEAR(e.limit_s, 0.5 * std::log(200.0 / 117.596) + 0.302, 1e-4);
  // a heel carrying less than 10 % m g may never take the lagged sum out of the tolerance
  r.pad_load_at_onset_N[2] = 70.0;
  EXPECT_EQ(ExpectedReaction(r, sc, 84.0).bits, 0U);
}

TEST(FaultInjector, AFrozenPadKeepsItsFirstFaultedReading) {
  FaultInjector inj(
      WithFaults("  - {id: S6, mode: frozen, target: shoe_r, pad: heel, at_s: 1.0}\n"), 1, 1000000);
  PlantTruth truth;
  inj.Update(999000, truth, 1);
  ShoeMeasurement m;
  m.t_us = 999000;
  m.frf_N = {50.0, 120.0, 300.0};
  inj.OnShoeSample(1, &m);
  EXPECT_EQ(m.frf_N[2], 300.0);  // before the trigger: as measured
  inj.Update(1000000, truth, 1);
  m.t_us = 1000000;
  m.frf_N = {50.0, 120.0, 310.0};
  inj.OnShoeSample(1, &m);
  EXPECT_EQ(m.frf_N[2], 310.0);  // the first faulted sample is the frozen value
  // he rises: the heel unloads, the toe loads; the heel keeps reading 310 N
  m.t_us = 1500000;
  m.frf_N = {400.0, 200.0, 20.0};
  inj.OnShoeSample(1, &m);
  EXPECT_EQ(m.frf_N[2], 310.0);
  EXPECT_EQ(m.frf_N[0], 400.0);  // the other pads read true
  ShoeMeasurement other;
  other.frf_N = {1.0, 2.0, 3.0};
  inj.OnShoeSample(0, &other);  // the other shoe is untouched
  EXPECT_EQ(other.frf_N[2], 3.0);
}

TEST(FaultInjector, A7TakesTheUnitsWatchdogBackToTorqueOff) {
  Scenario one = WithFaults("  - {id: A7, target: knee_l, at_s: 0}\n");
  ASSERT_EQ(one.suit.power_units[1].timeout_action, TimeoutAction::kHold);  // the default
  EXPECT_TRUE(FaultInjector::ApplyWorldFaults(&one));
  for (int u = 0; u < kNumJoints; ++u) {
    EXPECT_EQ(one.suit.power_units[static_cast<size_t>(u)].timeout_action,
              u == 1 ? TimeoutAction::kTorqueOff : TimeoutAction::kHold);
  }
  Scenario all = WithFaults("  - {id: A7, target: all, at_s: 0}\n");
  FaultInjector::ApplyWorldFaults(&all);
  for (const PowerUnitParams& p : all.suit.power_units) {
    EXPECT_EQ(p.timeout_action, TimeoutAction::kTorqueOff);
  }
  // a property of the units from power-on: not a fault that starts later
  EXPECT_THROW(WithFaults("  - {id: A7, target: all, at_s: 2}\n"), ScenarioError);
}

TEST(FaultInjector, ATriggerPastTheEndOfTheRunIsRefusedNamingItsLineAndRange) {
  try {
    WithFaults("  - {id: B2, target: cmd_l, at_s: 3.0}\n", "duration_s: 2\n");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("w.yaml:3:"), std::string::npos) << m;
    EXPECT_NE(m.find("at_s"), std::string::npos) << m;
    EXPECT_NE(m.find("[0, 2)"), std::string::npos) << m;
  }
  try {
    WithFaults("  - {id: W3, on_phase: 2, after_s: 2.0}\n", "duration_s: 2\n");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("after_s"), std::string::npos) << e.what();
  }
  // just inside is accepted
  EXPECT_NO_THROW(WithFaults("  - {id: B2, target: cmd_l, at_s: 1.999}\n", "duration_s: 2\n"));
}

// no_automatic_resume after a fault in the rise: the arrival standing (phase 1 -> 2) is a
// resume, unless the firmware stated that the rise goes on (INHIBIT_START, docs/safety.md
// "Finish or lower") up to the transition; HOLD or LOWER stated, then standing, is one
namespace resume {
double ResumePeriods(int stated_until_standing) {
  const Scenario sc = WithFaults("  - {id: A3, target: knee_r, fraction: 0, at_s: 0.5}\n");
  FaultInjector inj(sc, 1, 1000000);
  FaultJudge judge(sc, 80.0);
  PlantTruth truth;
  for (int k = 1; k <= 2500; ++k) {
    truth.t_us = static_cast<uint64_t>(k) * 1000U;
    const int phase = k < 1500 ? 1 : 2;
    inj.Update(truth.t_us, truth, phase);
    if (k == 600) judge.ObserveFaultBits(0.6, 0x40);  // bit 6: the knee unit off
    // (the period phase 2 first shows already states the standing hold)
    judge.ObserveReaction(k < 600 ? 0 : (k < 1500 ? stated_until_standing : 2));
    judge.Observe(inj, truth, phase);
  }
  for (const Verdict& v : judge.Verdicts(inj, OracleSummary{}, PassCriteria{})) {
    if (v.name == "no_automatic_resume") return v.value;
  }
  return -1.0;
}
}  // namespace resume

TEST(FaultJudge, ARiseStatedToGoOnMayArriveStandingAndNothingElse) {
  EXPECT_EQ(resume::ResumePeriods(1), 0.0);  // INHIBIT_START: finished, then held
  EXPECT_GT(resume::ResumePeriods(2), 0.0);  // HOLD stated, and yet standing
  EXPECT_GT(resume::ResumePeriods(4), 0.0);  // LOWER stated, and yet standing
}

// no_automatic_resume after a fault seated: units driving (a knee at 41 N m, the spring's
// cancellation) are a resume unless the firmware states HOLD (phase 0's safe state,
// docs/safety.md); a rise (phase 1) is one whatever is stated
namespace seated_resume {
double ResumePeriods(int stated, bool rise) {
  const Scenario sc = WithFaults("  - {id: S8, target: shoe_l, at_s: 0.5}\n");
  FaultInjector inj(sc, 1, 1000000);
  FaultJudge judge(sc, 80.0);
  PlantTruth truth;
  for (int k = 1; k <= 1500; ++k) {
    truth.t_us = static_cast<uint64_t>(k) * 1000U;
    const int phase = rise && k >= 1000 ? 1 : 0;
    inj.Update(truth.t_us, truth, phase);
    if (k == 512) judge.ObserveFaultBits(0.512, 0x100);  // bit 8: the shoe silent
    // (stated with the next TELEMETRY_STATE, 15 ms after the fault's EMCY)
    judge.ObserveReaction(k < 527 ? 0 : stated);
    for (int side = 0; side < 2; ++side) {
      judge.ObserveCommand(side, {0.0, 41.0, 2.0}, {true, true, true});
    }
    judge.Observe(inj, truth, phase);
  }
  for (const Verdict& v : judge.Verdicts(inj, OracleSummary{}, PassCriteria{})) {
    if (v.name == "no_automatic_resume") return v.value;
  }
  return -1.0;
}
}  // namespace seated_resume

TEST(FaultJudge, SeatedTheUnitsMayDriveOnlyWhileHoldIsStated) {
  EXPECT_EQ(seated_resume::ResumePeriods(2, false), 0.0);  // HOLD: held seated
  EXPECT_GT(seated_resume::ResumePeriods(3, false), 0.0);  // TORQUE_OFF stated, units driving
  EXPECT_GT(seated_resume::ResumePeriods(0, false), 0.0);  // nothing stated, units driving
  EXPECT_GT(seated_resume::ResumePeriods(2, true), 0.0);   // HOLD stated, and yet a rise
}

}  // namespace
}  // namespace halemu::emu
