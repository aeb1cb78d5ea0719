// SPDX-License-Identifier: MIT
// The Plant over the real Bullet backend: devices at rest against analytic values,
// determinism, timing, the hoist, the oracle, the trace.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "halemu/emu/oracle.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/recorder.hpp"

namespace halemu::emu {
namespace {

constexpr double kG = 9.81;

Scenario Seated(const std::string& extra = "") {
  return ParseScenario(
      "name: test\nduration_s: 5\nseed: 7\n"
      "start: {posture: seated, settle_s: 0.5}\n" +
          extra,
      "plant_world_test");
}

/// Runs the plant with every unit disabled for `seconds`, optionally recording.
void RunDisabled(Plant& plant, double seconds, Recorder* rec = nullptr) {
  const std::array<PowerUnitCommand, kNumJoints> off{};
  const uint64_t end = plant.TimeUs() + static_cast<uint64_t>(std::llround(seconds * 1e6));
  while (plant.TimeUs() < end) {
    plant.ApplyCommands(off);
    plant.Advance();
    if (rec) rec->Record(plant.Truth(), plant.Measurements(), ExternalSignals{});
  }
}

TEST(PlantWorld, SeatedAtRestTheFeetAndSeatCarryHisWeight) {
  Plant plant(Seated(), "bullet");
  RunDisabled(plant, 0.5);
  const PlantTruth& t = plant.Truth();
  double pads = 0.0;
  for (double f : t.pad_normal_N) pads += f;
  const double weight = plant.TotalMassKg() * kG;
  EXPECT_NEAR(pads + t.seat_force_N, weight, 0.02 * weight);
  EXPECT_GT(t.seat_force_N, 0.4 * weight);
  EXPECT_EQ(t.hoist_force_N, 0.0);
  EXPECT_TRUE(t.other_contacts.empty());
}

TEST(PlantWorld, FrfReadsEachPadsOwnForceWithinItsNoise) {
  Plant plant(Seated(), "bullet");
  RunDisabled(plant, 0.3);
  const PlantMeasurements& m = plant.Measurements();
  const PlantTruth& t = plant.Truth();
  // the sample is 1 ms old (latency 0.5 ms, period 1 ms): at rest the force barely changes
  const double tolerance = 5 * 1.5 + 1000.0 / 4095;
  for (int side = 0; side < 2; ++side) {
    ASSERT_GT(m.shoes[side].seq, 0u);
    for (int p = 0; p < 3; ++p) {
      EXPECT_NEAR(m.shoes[side].frf_N[p], t.pad_normal_N[side * 3 + p], tolerance)
          << "side " << side << " pad " << p;
    }
  }
}

TEST(PlantWorld, AccelerometerReadsGravityInTheBoxFrameAtRest) {
  // upright (seated, trunk ~0) and pitched forward 20 deg (held by his arms), no noise
  for (double trunk_deg : {0.0, 20.0}) {
    Scenario s = Seated("devices: {accelerometer: {noise_mps2: 0}}\n");
    s.start.trunk_rad = trunk_deg * M_PI / 180;
    Plant plant(s, "bullet");
    RunDisabled(plant, 1.0);
    const double phi = plant.Truth().trunk_angle_rad;
    EXPECT_NEAR(phi, trunk_deg * M_PI / 180, 0.05) << trunk_deg;
    const auto& f = plant.Measurements().accel.specific_force_mps2;
    // (-g sin phi, 0, g cos phi) within quantisation (0.02) and residual sway
    EXPECT_NEAR(f[0], -kG * std::sin(phi), 0.08) << trunk_deg;
    EXPECT_NEAR(f[1], 0.0, 0.03) << trunk_deg;
    EXPECT_NEAR(f[2], kG * std::cos(phi), 0.08) << trunk_deg;
    EXPECT_NEAR(std::atan2(-f[0], f[2]), phi, 0.01) << trunk_deg;
  }
}

TEST(PlantWorld, PotentiometersReadTheTrueAnglesThroughTheNominalCalibration) {
  Scenario s = Seated("suit: {power_units: {all: {pot_noise_counts: 0}}}\n");
  Plant plant(s, "bullet");
  RunDisabled(plant, 0.2);
  for (int i = 0; i < kNumJoints; ++i) {
    const double counts = plant.Measurements().power_units[i].pot_counts;
    // a 1 ms old sample of a joint at rest: within one count of the calibration
    EXPECT_NEAR(counts, 2048.0 + plant.Truth().q_rad[i] / kPotRadPerCount, 1.0) << i;
  }
}

TEST(PlantWorld, SamplesArriveAfterTheirLatency) {
  Scenario s = Seated(
      "devices: {shoe: {sample_period_ms: 2, latency_ms: 3}}\n"
      "suit: {power_units: {all: {sample_period_ms: 1, latency_ms: 0.2}}}\n");
  Plant plant(s, "bullet");
  EXPECT_EQ(plant.Measurements().shoes[0].seq, 0u);  // nothing before its latency
  RunDisabled(plant, 0.010);
  ASSERT_EQ(plant.TimeUs(), 10000u);
  // shoe: samples at 0, 2, 4, 6, 8 ms; available 3 ms later: the newest is from 6 ms
  EXPECT_EQ(plant.Measurements().shoes[0].t_us, 6000u);
  EXPECT_EQ(plant.Measurements().shoes[0].seq, 4u);
  // power unit: 9 ms sample available at 9.2 ms; 10 ms sample not before 10.2 ms
  EXPECT_EQ(plant.Measurements().power_units[0].t_us, 9000u);
}

TEST(PlantWorld, UnitWithoutCommandsTimesOutInThePlant) {
  Plant plant(Seated(), "bullet");
  std::array<PowerUnitCommand, kNumJoints> hold{};
  for (auto& c : hold) c = {0.0, true};
  for (int k = 0; k < 100; ++k) {
    plant.ApplyCommands(hold);
    plant.Advance();
  }
  EXPECT_TRUE(plant.Truth().unit_enabled[1]);
  // silence: 49 periods later still on, at 50 off with its status code
  for (int k = 0; k < 49; ++k) plant.Advance();
  EXPECT_TRUE(plant.Truth().unit_enabled[1]);
  plant.Advance();
  plant.Advance();
  EXPECT_FALSE(plant.Truth().unit_enabled[1]);
  EXPECT_EQ(plant.Truth().unit_fault[1], PowerUnitFault::kCommandTimeout);
  plant.Advance();
  plant.Advance();
  EXPECT_EQ(plant.Measurements().power_units[1].fault, PowerUnitFault::kCommandTimeout);
  // a disable acknowledges it
  RunDisabled(plant, 0.002);
  EXPECT_EQ(plant.Truth().unit_fault[1], PowerUnitFault::kNone);
}

TEST(PlantWorld, HoistIsSlackSeatedAndStanding) {
  // seated, for a while
  {
    Plant plant(Seated(), "bullet");
    for (int k = 0; k < 10; ++k) {
      RunDisabled(plant, 0.1);
      EXPECT_EQ(plant.Truth().hoist_force_N, 0.0);
    }
  }
  // standing (the initial posture; without a controller he will not stay up): the rope
  // from the anchor to the attachment point is shorter than its rest length by > 0.4 m
  Scenario s = Seated();
  s.start.posture = StartSpec::Posture::kStanding;
  s.start.settle_s = 0.0;
  Plant plant(s, "bullet");
  const PlantTruth& t = plant.Truth();
  const HoistParams& h = s.hoist;
  const Eigen::Vector3d attach = t.pelvis_m + h.attach_in_root_m;  // trunk upright
  const double length = std::hypot(h.anchor_x_m - attach.x(), h.anchor_z_m - attach.z());
  EXPECT_LT(length, h.anchor_z_m - h.engage_height_m - 0.4);
  EXPECT_EQ(t.hoist_force_N, 0.0);
}

TEST(PlantWorld, HoistCatchesACollapseWithoutAChair) {
  // standing, no chair, no controller: he collapses and the sling takes his weight
  Scenario s = Seated();
  s.chair.present = false;
  s.start.posture = StartSpec::Posture::kStanding;
  s.start.settle_s = 0.0;
  Plant plant(s, "bullet");
  Oracle oracle(plant);
  std::array<PowerUnitCommand, kNumJoints> off{};
  double max_hoist = 0.0;
  for (int k = 0; k < 3000; ++k) {
    plant.ApplyCommands(off);
    plant.Advance();
    oracle.Observe(plant.Truth(), -1);
    max_hoist = std::max(max_hoist, plant.Truth().hoist_force_N);
  }
  EXPECT_GT(max_hoist, 100.0);
  EXPECT_GT(oracle.Summary().max_hoist_N, s.oracle.hoist_loaded_N);
  // the pelvis stays well above the floor
  EXPECT_GT(plant.Truth().pelvis_m.z(), 0.15);
}

TEST(PlantWorld, SameSeedSameTraceDifferentSeedDifferentNoise) {
  const Scenario s = Seated();
  Recorder a, b, c;
  {
    Plant plant(s, "bullet");
    RunDisabled(plant, 0.3, &a);
  }
  {
    Plant plant(s, "bullet");
    RunDisabled(plant, 0.3, &b);
  }
  {
    Plant plant(s, "bullet");
    plant.Reset(8);
    RunDisabled(plant, 0.3, &c);
  }
  std::ostringstream csv_a, csv_b, csv_c;
  a.WriteCsv(csv_a);
  b.WriteCsv(csv_b);
  c.WriteCsv(csv_c);
  EXPECT_EQ(csv_a.str(), csv_b.str());
  EXPECT_NE(csv_a.str(), csv_c.str());
  // the noise differs, the physics (no feedback from the sensors here) does not
  ASSERT_EQ(a.Rows().size(), c.Rows().size());
  const TraceRow& ra = a.Rows().back();
  const TraceRow& rc = c.Rows().back();
  EXPECT_EQ(ra.theta_true_rad[1], rc.theta_true_rad[1]);
  EXPECT_NE(ra.frf_N[1], rc.frf_N[1]);
}

TEST(PlantWorld, ResetReplaysTheRunBitForBit) {
  Plant plant(Seated(), "bullet");
  Recorder first, second;
  RunDisabled(plant, 0.2, &first);
  plant.Reset(7);
  RunDisabled(plant, 0.2, &second);
  std::ostringstream x, y;
  first.WriteCsv(x);
  second.WriteCsv(y);
  EXPECT_EQ(x.str(), y.str());
}

TEST(PlantWorld, TraceHasTheContractColumns) {
  const std::string header = TraceCsvHeader();
  const std::string expected_start =
      "t,phase,theta_hip_l_true,theta_hip_l_meas,tau_hip_l_cmd,tau_hip_l_applied,"
      "theta_hip_r_true,theta_hip_r_meas,tau_hip_r_cmd,tau_hip_r_applied,theta_knee_l_true";
  EXPECT_EQ(header.rfind(expected_start, 0), 0u) << header;
  EXPECT_NE(header.find(",tau_ankle_r_applied,x_cop_true,x_cop_meas,cop_pct,frf_toe_l,frf_ball_l,"
                        "frf_heel_l,frf_toe_r,frf_ball_r,frf_heel_r,trunk_angle,seat_force,"
                        "hoist_force,com_x,com_z,bus_load"),
            std::string::npos)
      << header;
  // unknown outside signals are empty fields; every line has as many fields as the header
  Plant plant(Seated(), "bullet");
  RunDisabled(plant, 0.002);
  const std::string line =
      TraceCsvLine(MakeTraceRow(plant.Truth(), plant.Measurements(), ExternalSignals{}));
  auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  EXPECT_EQ(count(line), count(header));
  EXPECT_EQ(line.substr(0, 10), "0.002000,,");
}

TEST(PlantWorld, OracleCountsAStopViolationAndOtherContacts) {
  // a scenario asking for both, judged on a truth we construct (the oracle reads truth only)
  Scenario s = Seated("pass: {joints_within_stops: true, no_other_contact: true, no_fall: true}\n");
  Oracle oracle(s, {-0.35, -0.09, -0.70}, {2.09, 2.36, 0.44});
  PlantTruth t;
  t.seat_force_N = 500.0;
  t.q_rad = {1.3, 1.57, 0.2, 1.3, 1.57, 0.2};
  oracle.Observe(t, 0);
  t.t_us = 1000;
  t.q_rad[2] = 0.44 + 0.1;  // ankle_l 0.1 rad past its stop
  t.other_contacts = {"shank_l"};
  oracle.Observe(t, 0);
  t.t_us = 2000;
  t.pelvis_velocity_mps.z() = -1.0;  // fast descent...
  for (int k = 0; k < 30; ++k) {
    t.t_us += 1000;
    oracle.Observe(t, 0);
  }
  const auto verdicts = oracle.Verdicts();
  ASSERT_EQ(verdicts.size(), 3u);
  for (const Verdict& v : verdicts) EXPECT_FALSE(v.pass) << v.name;
  EXPECT_NEAR(oracle.Summary().max_stop_excursion_rad, 0.1, 1e-9);
  EXPECT_EQ(oracle.Summary().falls, 1);
}

/// A stuck knee pot, a silent accelerometer and a knee unit that lost its torque.
class TestFaults : public DeviceHooks {
 public:
  bool OnPowerUnitSample(int unit, PowerUnitMeasurement* m) override {
    if (unit == 1) m->pot_counts = 1234;
    return true;
  }
  bool OnAccelSample(AccelMeasurement* /*m*/) override { return false; }
  void OnUnitTorque(int unit, uint64_t /*t_us*/, double* tau) override {
    if (unit == 4) *tau = 0.0;
  }
};

TEST(PlantWorld, DeviceHooksAlterMeasurementsButNeverTheTruth) {
  Plant plant(Seated(), "bullet");
  TestFaults faults;
  RunDisabled(plant, 0.01);
  const uint32_t accel_seq = plant.Measurements().accel.seq;
  ASSERT_GT(accel_seq, 0u);
  plant.SetDeviceHooks(&faults);
  std::array<PowerUnitCommand, kNumJoints> push{};
  for (auto& c : push) c = {-20.0, true};
  for (int k = 0; k < 100; ++k) {
    plant.ApplyCommands(push);
    plant.Advance();
  }
  const PlantMeasurements& m = plant.Measurements();
  EXPECT_EQ(m.power_units[1].pot_counts, 1234);
  EXPECT_NE(m.power_units[4].pot_counts, 1234);
  // the truth keeps the real angle
  EXPECT_GT(plant.Truth().q_rad[1], 1.0);
  // the accelerometer went silent: after the one sample already in flight, nothing new
  EXPECT_EQ(m.accel.seq, accel_seq + 1);
  // knee_r applies nothing although commanded, knee_l applies its command
  EXPECT_EQ(plant.Truth().tau_applied_Nm[4], 0.0);
  EXPECT_NEAR(plant.Truth().tau_applied_Nm[1], -20.0, 1.0);
  plant.SetDeviceHooks(nullptr);
}

}  // namespace
}  // namespace halemu::emu
