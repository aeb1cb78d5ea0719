// SPDX-License-Identifier: MIT
// The emulated CAN nodes of `halemu run`: what a node encodes from the plant's device models
// is what the codec decodes (against the measurement itself and hand-computed schedules), the
// power units' command checks, the monitor's telemetry, and the firmware config file.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "halemu/bridge/protocol.hpp"
#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/emu/app/firmware_config.hpp"
#include "halemu/emu/app/nodes.hpp"
#include "halemu/emu/plant.hpp"

namespace halemu::emu {
namespace {

namespace br = halemu::bridge;

br::Frame AsFrame(const br::Payload& p) { return br::ToFrame(p, br::DefaultBusProfile()); }

// ---- power units ----

TEST(RunNodes, PowerUnitFrameDecodesToTheMeasurementWithinOneLsb) {
  // GIVEN a sample of power unit 4 (knee_r)
  PowerUnitNodeAdapter node(4);
  node.Reset();
  PowerUnitMeasurement m;
  m.seq = 1;
  m.pot_counts = 3001;
  m.current_A = -12.34;
  m.torque_estimate_Nm = -74.04;
  m.enabled = true;
  m.fault = PowerUnitFault::kCommandTimeout;
  // WHEN the node answers a SYNC
  br::Payload p;
  ASSERT_TRUE(node.OnSync(m, &p));
  // THEN the codec reads the same values from PU_KNEE_R_STATUS (0x104)
  EXPECT_EQ(p.id, 0x104u);
  br::PowerUnitStatus s;
  int index = -1;
  br::CounterTracker tracker;
  ASSERT_EQ(br::UnpackPowerUnitStatus(p.id, p.data, p.dlc, &s, &index, &tracker),
            br::DecodeStatus::kOk);
  EXPECT_EQ(index, 4);
  EXPECT_EQ(s.pot_counts, 3001);
  EXPECT_NEAR(s.current_A, -12.34, 0.005);
  EXPECT_NEAR(s.torque_estimate_Nm, -74.04, 0.005);
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.fault_code, 1);  // kCommandTimeout
  EXPECT_EQ(s.alive_counter, 0);
}

TEST(RunNodes, PowerUnitIsSilentWithoutANewSampleAndCountsPerFrame) {
  PowerUnitNodeAdapter node(0);
  node.Reset();
  PowerUnitMeasurement m;
  br::Payload p;
  // no sample yet (seq 0): silent
  EXPECT_FALSE(node.OnSync(m, &p));
  // samples 1, 1 (repeated: a dropped sample), 2, then 3..20: the alive counter counts frames
  m.seq = 1;
  ASSERT_TRUE(node.OnSync(m, &p));
  EXPECT_FALSE(node.OnSync(m, &p));
  for (uint32_t seq = 2; seq <= 20; ++seq) {
    m.seq = seq;
    ASSERT_TRUE(node.OnSync(m, &p));
    EXPECT_EQ(br::ExtractRaw(p.data, br::FindMessage(p.id)->signals[1]), (seq - 1) % 16);
  }
}

/// A short seated world, advanced a few periods so every device has delivered samples. Held
/// as built through the settle (settle_hold): the units are off, and an off unit's gear
/// (3 N m breakaway) does not hold the knee spring's ~40 N m, so without the hold his knees
/// would be extending and the accelerometer not at rest.
Plant& SeatedPlant() {
  static Plant plant(ParseScenario("name: nodes\nduration_s: 1\nseed: 3\n"
                                   "start: {posture: seated, settle_s: 0.1, settle_hold: true}\n",
                                   "run_nodes_test"),
                     "bullet");
  static bool advanced = false;
  if (!advanced) {
    const std::array<PowerUnitCommand, kNumJoints> off{};
    for (int k = 0; k < 6; ++k) {
      plant.ApplyCommands(off);
      plant.Advance();
    }
    advanced = true;
  }
  return plant;
}

TEST(RunNodes, EveryDeviceFrameOfThePlantDecodesToWhatThePlantMeasured) {
  const PlantMeasurements& m = SeatedPlant().Measurements();
  br::Payload p;
  // power units: pot exact, current and torque to the 0.01 LSB
  for (int i = 0; i < 6; ++i) {
    ASSERT_GT(m.power_units[i].seq, 0u);
    PowerUnitNodeAdapter node(i);
    ASSERT_TRUE(node.OnSync(m.power_units[i], &p));
    br::PowerUnitStatus s;
    int index = -1;
    ASSERT_EQ(br::UnpackPowerUnitStatus(p.id, p.data, p.dlc, &s, &index), br::DecodeStatus::kOk);
    EXPECT_EQ(index, i);
    EXPECT_EQ(s.pot_counts, m.power_units[i].pot_counts);
    EXPECT_NEAR(s.current_A, m.power_units[i].current_A, 0.0051);
    EXPECT_NEAR(s.torque_estimate_Nm, m.power_units[i].torque_estimate_Nm, 0.0051);
    EXPECT_EQ(s.enabled, m.power_units[i].enabled);
  }
  // shoes (even SYNC only): FRF to 0.25 N (0.5 N LSB), air bag to 0.05 kg
  for (int side = 0; side < 2; ++side) {
    ShoeNodeAdapter node(side);
    ASSERT_GT(m.shoes[side].seq, 0u);
    EXPECT_FALSE(node.OnSync(1, m.shoes[side], &p));
    ASSERT_TRUE(node.OnSync(2, m.shoes[side], &p));
    br::ShoeFrf f;
    int decoded_side = -1;
    ASSERT_EQ(br::UnpackShoeFrf(p.id, p.data, p.dlc, &f, &decoded_side), br::DecodeStatus::kOk);
    EXPECT_EQ(decoded_side, side);
    double sum = 0.0;
    for (int pad = 0; pad < 3; ++pad) {
      EXPECT_NEAR(f.frf_N[pad], m.shoes[side].frf_N[pad], 0.2501);
      sum += m.shoes[side].frf_N[pad];
    }
    EXPECT_GT(sum, 50.0);  // seated, the feet carry part of his weight
    EXPECT_NEAR(f.airbag_kg, m.shoes[side].airbag_kg, 0.0501);
  }
  // accelerometer: 0.00125 m/s^2 LSB; at rest it reads about +g on z
  AccelNodeAdapter accel;
  ASSERT_TRUE(accel.OnSync(4, m.accel, &p));
  br::Accelerometer a;
  ASSERT_EQ(br::UnpackAccelerometer(p.id, p.data, p.dlc, &a), br::DecodeStatus::kOk);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.specific_force_mps2[i], m.accel.specific_force_mps2[i], 0.000626);
  }
  EXPECT_NEAR(std::hypot(a.specific_force_mps2[0], a.specific_force_mps2[2]), 9.81, 0.3);
}

TEST(RunNodes, ShoeReadingsBeyondTheBusRangeSaturate) {
  ShoeNodeAdapter node(1);
  ShoeMeasurement m;
  m.seq = 1;
  m.frf_N = {1200.0, 10.0, 0.0};
  m.airbag_kg = 230.0;
  br::Payload p;
  ASSERT_TRUE(node.OnSync(0, m, &p));
  br::ShoeFrf f;
  int side = -1;
  ASSERT_EQ(br::UnpackShoeFrf(p.id, p.data, p.dlc, &f, &side), br::DecodeStatus::kOk);
  EXPECT_EQ(f.frf_N[0], 1000.0F);
  EXPECT_EQ(f.frf_N[1], 10.0F);
  EXPECT_NEAR(f.airbag_kg, 200.0F, 0.05F);
}

// ---- timers ----

TEST(RunNodes, EstopPanelSendsEveryTenMillisecondsAndAChangeAtMostFiveAfterTheLast) {
  EstopPanel panel;
  panel.Reset();
  std::vector<uint64_t> sent_ms;
  std::vector<bool> pressed;
  br::CounterTracker tracker;
  for (uint64_t t_ms = 0; t_ms <= 50; ++t_ms) {
    if (t_ms == 12) panel.SetButtons(true, false);
    br::Payload p;
    if (!panel.Poll(t_ms * 1000, &p)) continue;
    br::EstopStatus s;
    ASSERT_EQ(br::UnpackEstop(p.id, p.data, p.dlc, &s, &tracker), br::DecodeStatus::kOk);
    sent_ms.push_back(t_ms);
    pressed.push_back(s.pressed);
  }
  // by hand: 0, 10, the press at 12 waits for 10 + 5 = 15, then the timer restarts
  EXPECT_EQ(sent_ms, (std::vector<uint64_t>{0, 10, 15, 25, 35, 45}));
  EXPECT_EQ(pressed, (std::vector<bool>{false, false, true, true, true, true}));
}

TEST(RunNodes, HeartbeatEveryHundredMillisecondsFromItsPhase) {
  HeartbeatTimer hb(br::Node::kShoeR, 3000);
  hb.Reset();
  std::vector<uint64_t> sent_ms;
  br::CounterTracker tracker;
  for (uint64_t t_ms = 0; t_ms <= 300; ++t_ms) {
    br::Payload p;
    if (!hb.Poll(t_ms * 1000, &p)) continue;
    EXPECT_EQ(p.id, 0x708u);
    br::Heartbeat h;
    br::Node node{};
    ASSERT_EQ(br::UnpackHeartbeat(p.id, p.data, p.dlc, &h, &node, &tracker), br::DecodeStatus::kOk);
    EXPECT_EQ(node, br::Node::kShoeR);
    EXPECT_EQ(h.state, br::NodeState::kOperational);
    sent_ms.push_back(t_ms);
  }
  EXPECT_EQ(sent_ms, (std::vector<uint64_t>{3, 103, 203}));
}

// ---- torque commands ----

br::Frame Command(int side, uint8_t alive, float hip, float knee, float ankle) {
  br::TorqueCommand c;
  c.torque_Nm[0] = hip;
  c.torque_Nm[1] = knee;
  c.torque_Nm[2] = ankle;
  c.enable[0] = true;
  c.enable[1] = true;
  c.enable[2] = false;
  c.alive_counter = alive;
  br::Payload p;
  EXPECT_EQ(br::PackTorqueCommand(side, c, &p), br::PackStatus::kOk);
  return AsFrame(p);
}

TEST(RunNodes, PowerUnitsApplyValidCommandsAndDropCorruptOnesAsADriveWould) {
  TorqueCommandReceiver rx;
  rx.Reset();
  int side = -1;
  std::array<PowerUnitCommand, 3> cmds{};
  // a valid command for the right leg
  ASSERT_EQ(rx.Receive(Command(1, 0, 10.5F, -20.25F, 3.0F), &side, &cmds), br::DecodeStatus::kOk);
  EXPECT_EQ(side, 1);
  EXPECT_NEAR(cmds[0].torque_Nm, 10.5, 0.005);
  EXPECT_NEAR(cmds[1].torque_Nm, -20.25, 0.005);
  EXPECT_NEAR(cmds[2].torque_Nm, 3.0, 0.005);
  EXPECT_TRUE(cmds[0].enable);
  EXPECT_FALSE(cmds[2].enable);
  // the same frame again (stale replay): dropped
  EXPECT_EQ(rx.Receive(Command(1, 0, 10.5F, -20.25F, 3.0F), &side, &cmds),
            br::DecodeStatus::kCounterRepeated);
  // a flipped bit: E2E catches it
  br::Frame corrupt = Command(1, 1, 50.0F, 0.0F, 0.0F);
  corrupt.data[3] ^= 0x10;
  EXPECT_EQ(rx.Receive(corrupt, &side, &cmds), br::DecodeStatus::kE2eFailed);
  // a short frame
  br::Frame short_frame = Command(1, 1, 0.0F, 0.0F, 0.0F);
  short_frame.len = 7;
  EXPECT_EQ(rx.Receive(short_frame, &side, &cmds), br::DecodeStatus::kWrongDlc);
  // the next valid one is applied; the left leg saw nothing
  cmds = {};
  ASSERT_EQ(rx.Receive(Command(1, 1, 1.0F, 2.0F, 3.0F), &side, &cmds), br::DecodeStatus::kOk);
  EXPECT_NEAR(cmds[1].torque_Nm, 2.0, 0.005);
  EXPECT_EQ(rx.Stats(1).accepted, 2u);
  EXPECT_EQ(rx.Stats(1).dropped_counter, 1u);
  EXPECT_EQ(rx.Stats(1).dropped_e2e, 1u);
  EXPECT_EQ(rx.Stats(1).dropped_dlc, 1u);
  EXPECT_EQ(rx.Stats(1).Dropped(), 3u);
  EXPECT_EQ(rx.Stats(0).accepted + rx.Stats(0).Dropped(), 0u);
}

TEST(RunNodes, ACommandMasqueradingUnderTheOtherLegsIdentifierFailsE2e) {
  TorqueCommandReceiver rx;
  br::Frame f = Command(0, 0, 5.0F, 5.0F, 5.0F);
  f.id = br::TorqueCommandId(1);  // data ID differs: CRC no longer matches
  int side = -1;
  std::array<PowerUnitCommand, 3> cmds{};
  EXPECT_EQ(rx.Receive(f, &side, &cmds), br::DecodeStatus::kE2eFailed);
}

// ---- monitor ----

TEST(RunNodes, MonitorShowsTheFirmwareTelemetry) {
  PatientMonitorNode monitor;
  monitor.Reset();
  EXPECT_FALSE(monitor.Display().valid);
  br::Payload p;
  br::TelemetryJointsLeft l;
  l.joint_angle_rad[1] = 1.234F;
  l.trunk_angle_rad = 0.3F;
  ASSERT_EQ(br::PackTelemetryJointsLeft(l, &p), br::PackStatus::kOk);
  ASSERT_EQ(monitor.Receive(AsFrame(p)), br::DecodeStatus::kOk);
  // joints alone do not light the display
  EXPECT_FALSE(monitor.Display().valid);
  EXPECT_NEAR(monitor.View().theta_rad[1], 1.234, 0.0005);
  br::TelemetryState st;
  st.phase = 2;
  st.cop_x_m = 0.0805F;
  st.cop_pct = 55.5F;
  ASSERT_EQ(br::PackTelemetryState(st, &p), br::PackStatus::kOk);
  ASSERT_EQ(monitor.Receive(AsFrame(p)), br::DecodeStatus::kOk);
  const MonitorDisplay d = monitor.Display();
  EXPECT_TRUE(d.valid);
  EXPECT_EQ(d.phase, 2);
  EXPECT_NEAR(d.x_cop_m, 0.0805, 0.00026);
  EXPECT_NEAR(d.cop_pct, 55.5, 0.051);
  // a wrong-length telemetry frame is ignored and counted
  br::Frame bad = AsFrame(p);
  bad.len = 4;
  EXPECT_NE(monitor.Receive(bad), br::DecodeStatus::kOk);
  EXPECT_EQ(monitor.Rejected(), 1u);
  EXPECT_EQ(monitor.Display().phase, 2);
}

TEST(RunNodes, MonitorKeepsTheLastJointReferencesAndNoneBeforeTheFirst) {
  PatientMonitorNode monitor;
  monitor.Reset();
  // before the first TELEMETRY_JOINT_REFS: no reference (the trace's empty field)
  for (double r : monitor.View().theta_ref_rad) EXPECT_TRUE(std::isnan(r));
  br::TelemetryJointRefs refs;
  const float want[6] = {1.301F, 1.499F, 0.213F, 1.2F, 0.4F, 0.0F};
  for (int i = 0; i < 6; ++i) refs.ref_rad[i] = want[i];
  refs.ankle_valid[0] = true;  // left ankle in a position loop, right one on the COP
  br::Payload p;
  ASSERT_EQ(br::PackTelemetryJointRefs(refs, &p), br::PackStatus::kOk);
  EXPECT_TRUE(PatientMonitorNode::IsTelemetry(AsFrame(p)));
  ASSERT_EQ(monitor.Receive(AsFrame(p)), br::DecodeStatus::kOk);
  // within half a count of 2 mrad
  for (int i = 0; i < 5; ++i)
    EXPECT_NEAR(monitor.View().theta_ref_rad[i], want[i], 0.001 + 1e-6) << i;
  EXPECT_TRUE(std::isnan(monitor.View().theta_ref_rad[5]));
  // the references alone do not light the display, and a bad frame keeps the last ones
  EXPECT_FALSE(monitor.Display().valid);
  br::Frame bad = AsFrame(p);
  bad.len = 7;
  EXPECT_EQ(monitor.Receive(bad), br::DecodeStatus::kWrongDlc);
  EXPECT_NEAR(monitor.View().theta_ref_rad[1], 1.499, 0.001 + 1e-6);
}

// ---- firmware.yaml ----

TEST(RunFirmwareConfig, ParamsFileMergedWithOverridesAndTheScenariosPeriod) {
  const std::string params = ::testing::TempDir() + "/run_nodes_params.yaml";
  {
    std::ofstream out(params);
    out << "rise_period_s: 3.0\nhip_kp_Nm_per_rad: [90, 95]\n";
  }
  const Scenario sc = ParseScenario("name: fw\nfirmware:\n  params_file: " + params +
                                        "\n  overrides: {rise_period_s: 3.5, cop_ref_m: 0.12}\n",
                                    "run_nodes_test");
  const YAML::Node y = YAML::Load(FirmwareConfigYaml(sc));
  ASSERT_TRUE(y.IsMap());
  EXPECT_EQ(y.size(), 4u);
  EXPECT_DOUBLE_EQ(y["rise_period_s"].as<double>(), 3.5);  // the override wins
  EXPECT_DOUBLE_EQ(y["cop_ref_m"].as<double>(), 0.12);
  ASSERT_TRUE(y["hip_kp_Nm_per_rad"].IsSequence());
  EXPECT_DOUBLE_EQ(y["hip_kp_Nm_per_rad"][1].as<double>(), 95.0);
  EXPECT_EQ(y["control_period_us"].as<uint64_t>(), 1000u);
  std::remove(params.c_str());
}

TEST(RunFirmwareConfig, AFirmwarePeriodOtherThanTheScenariosIsRejectedNamingTheKey) {
  const Scenario sc = ParseScenario(
      "name: fw\ncontrol_period_s: 0.001\nfirmware:\n  overrides: {control_period_us: 2000}\n",
      "run_nodes_test.yaml");
  try {
    (void)FirmwareConfigYaml(sc);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("control_period_us"), std::string::npos) << what;
    EXPECT_NE(what.find("run_nodes_test.yaml:4"), std::string::npos) << what;
  }
}

TEST(RunFirmwareConfig, AParamsFileThatIsNotAMapIsNamed) {
  const std::string params = ::testing::TempDir() + "/run_nodes_list.yaml";
  {
    std::ofstream out(params);
    out << "- rise_period_s\n- 3.0\n";
  }
  const Scenario sc =
      ParseScenario("name: fw\nfirmware: {params_file: " + params + "}\n", "run_nodes_test");
  try {
    (void)FirmwareConfigYaml(sc);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("run_nodes_list.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("expected a map"), std::string::npos) << what;
  }
  std::remove(params.c_str());
}

TEST(RunFirmwareConfig, AValueTheFirmwareRefusesIsReportedWhereItWasWritten) {
  // in the params file: at its own line there, not at the generated firmware.yaml's
  const std::string params = ::testing::TempDir() + "/run_nodes_bad_value.yaml";
  {
    std::ofstream out(params);
    out << "rise_period_s: 3.0\nstart_hip_rad: 3.0\n";
  }
  const Scenario sc =
      ParseScenario("name: fw\nfirmware: {params_file: " + params + "}\n", "run_nodes_test");
  try {
    (void)FirmwareConfigYaml(sc);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("run_nodes_bad_value.yaml:2: firmware.params_file: start_hip_rad"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("allowed [1.6, 2.2]"), std::string::npos) << what;
    EXPECT_EQ(what.find("firmware.yaml"), std::string::npos) << what;
  }
  std::remove(params.c_str());
  // an override: at the scenario's line
  const Scenario over = ParseScenario(
      "name: fw\nfirmware:\n  overrides:\n    rise_period_s: 3.0\n    start_hip_rad: 3.0\n",
      "run_nodes_test.yaml");
  try {
    (void)FirmwareConfigYaml(over);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("run_nodes_test.yaml:5: firmware.overrides: start_hip_rad"),
              std::string::npos)
        << what;
  }
}

TEST(RunFirmwareConfig, LockstepWidensTheWallClockMonitorsRealtimeKeepsThem) {
  const std::vector<std::string> lock = FirmwareMonitorArgs(true, 0, {});
  EXPECT_EQ(lock,
            (std::vector<std::string>{"--sync-timeout-ms", std::to_string(kLockstepSyncTimeoutMs),
                                      "--watchdog-ms", std::to_string(kLockstepWatchdogMs)}));
  // --firmware-sync-timeout-ms and --firmware-arg win
  EXPECT_EQ(FirmwareMonitorArgs(true, 300, {"--watchdog-ms=500"}),
            (std::vector<std::string>{"--sync-timeout-ms", "300"}));
  EXPECT_TRUE(
      FirmwareMonitorArgs(true, 0, {"--sync-timeout-ms=20000", "--watchdog-ms", "9"}).empty());
  // a real bus in real time: the firmware's own 100 ms / 1000 ms stay
  EXPECT_TRUE(FirmwareMonitorArgs(false, 0, {}).empty());
  EXPECT_TRUE(FirmwareMonitorArgs(false, 300, {}).empty());
}

}  // namespace
}  // namespace halemu::emu
