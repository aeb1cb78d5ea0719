// SPDX-License-Identifier: MIT
// The frames the controller sends: torque commands every period (values, enables, alive
// counters, E2E as a receiver checks them), telemetry every 20 ms, heartbeat every 100 ms,
// EMCY_CONTROLLER on a fault change with its 20 ms inhibit time, and the clean-stop batch.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "halemu/fw/platform/output_scheduler.hpp"

namespace halemu::fw {
namespace {

namespace br = halemu::bridge;

std::vector<br::Payload> Build(OutputScheduler* s, uint64_t t_us, const Outputs& out) {
  br::Payload p[kMaxFramesPerPeriod];
  const size_t n = s->BuildPeriod(t_us, out, p);
  return std::vector<br::Payload>(p, p + n);
}

int CountId(const std::vector<br::Payload>& v, uint32_t id) {
  int n = 0;
  for (const br::Payload& p : v) n += p.id == id ? 1 : 0;
  return n;
}

TEST(OutputScheduler, TorqueCommandsCarryTheCoreOutputsWithValidE2eAndCounters) {
  OutputScheduler s;
  Outputs out;
  out.torque_cmd_Nm = {12.34F, -5.0F, 0.5F, -30.0F, 41.0F, -0.01F};
  out.enable = {true, false, true, true, true, false};
  // a receiver that tolerates no lost frame (max_step 1) must accept every one of 40 periods
  br::CounterTracker rx[2];
  rx[0].max_step = 1;
  rx[1].max_step = 1;
  for (int k = 0; k < 40; ++k) {
    const std::vector<br::Payload> frames = Build(&s, 1000U * static_cast<uint64_t>(k), out);
    int seen = 0;
    for (const br::Payload& p : frames) {
      if (p.id != br::TorqueCommandId(0) && p.id != br::TorqueCommandId(1)) continue;
      br::TorqueCommand cmd;
      int side = -1;
      const int expect_side = p.id == br::TorqueCommandId(0) ? 0 : 1;
      ASSERT_EQ(br::UnpackTorqueCommand(p.id, p.data, p.dlc, &cmd, &side, &rx[expect_side]),
                br::DecodeStatus::kOk)
          << "period " << k;
      EXPECT_EQ(side, expect_side);
      EXPECT_EQ(cmd.alive_counter, k % 16);
      for (int j = 0; j < kJointsPerLeg; ++j) {
        EXPECT_NEAR(cmd.torque_Nm[j], out.torque_cmd_Nm[JointIndex(side, j)], 0.005F);
        EXPECT_EQ(cmd.enable[j], out.enable[JointIndex(side, j)]);
      }
      ++seen;
    }
    EXPECT_EQ(seen, 2);
  }
  EXPECT_EQ(s.CommandFrames(), 80U);
}

TEST(OutputScheduler, LeftCommandGoesOutBeforeTheRight) {
  OutputScheduler s;
  const std::vector<br::Payload> f = Build(&s, 0, Outputs{});
  int left = -1, right = -1;
  for (size_t i = 0; i < f.size(); ++i) {
    if (f[i].id == br::TorqueCommandId(0)) left = static_cast<int>(i);
    if (f[i].id == br::TorqueCommandId(1)) right = static_cast<int>(i);
  }
  ASSERT_GE(left, 0);
  EXPECT_EQ(right, left + 1);
}

TEST(OutputScheduler, NonFiniteTorqueIsSentAsDisabledZero) {
  OutputScheduler s;
  Outputs out;
  out.torque_cmd_Nm[1] = std::nanf("");
  out.enable = {true, true, true, true, true, true};
  for (const br::Payload& p : Build(&s, 0, out)) {
    if (p.id != br::TorqueCommandId(0)) continue;
    br::TorqueCommand cmd;
    int side = 0;
    ASSERT_EQ(br::UnpackTorqueCommand(p.id, p.data, p.dlc, &cmd, &side), br::DecodeStatus::kOk);
    EXPECT_FALSE(cmd.enable[1]);
    EXPECT_EQ(cmd.torque_Nm[1], 0.0F);
    EXPECT_TRUE(cmd.enable[0]);
  }
}

TEST(OutputScheduler, TelemetryEvery20msAndHeartbeatEvery100msAt1kHz) {
  OutputScheduler s;
  int telemetry = 0, joints_l = 0, joints_r = 0, heartbeats = 0;
  Outputs out;
  out.telemetry.phase = Phase::kStanding;
  out.telemetry.joint_angle_rad[JointIndex(kRight, kKnee)] = 0.25F;
  for (int k = 0; k < 1000; ++k) {
    const std::vector<br::Payload> f = Build(&s, 5000U + 1000U * static_cast<uint64_t>(k), out);
    telemetry += CountId(f, br::kTelemetryStateId);
    joints_l += CountId(f, br::kTelemetryJointsLeftId);
    joints_r += CountId(f, br::kTelemetryJointsRightId);
    heartbeats += CountId(f, br::HeartbeatId(br::Node::kController));
    for (const br::Payload& p : f) {
      if (p.id == br::kTelemetryStateId) {
        br::TelemetryState st;
        ASSERT_EQ(br::UnpackTelemetryState(p.id, p.data, p.dlc, &st), br::DecodeStatus::kOk);
        EXPECT_EQ(st.phase, 2);
      }
      if (p.id == br::kTelemetryJointsRightId) {
        br::TelemetryJointsRight jr;
        ASSERT_EQ(br::UnpackTelemetryJointsRight(p.id, p.data, p.dlc, &jr), br::DecodeStatus::kOk);
        EXPECT_NEAR(jr.joint_angle_rad[kKnee], 0.25F, 0.0005F);
      }
    }
  }
  // one second: 1000 ms / 20 ms and 1000 ms / 100 ms
  EXPECT_EQ(telemetry, 50);
  EXPECT_EQ(joints_l, 50);
  EXPECT_EQ(joints_r, 50);
  EXPECT_EQ(heartbeats, 10);
}

TEST(OutputScheduler, JointReferencesGoOutAtTheirOffsetHalfwayBetweenTheOtherTelemetry) {
  // timers start at the first period t0 = 5 ms; TELEMETRY_JOINT_REFS (cycle 20 ms, offset
  // 10 ms in the DBC) goes out in the periods t - t0 = 10, 30, 50 .. ms, the other telemetry
  // frames at 0, 20, 40 .. ms and the heartbeat at 0, 100, ..: never two telemetry groups in
  // one period
  OutputScheduler s;
  Outputs out;
  out.telemetry.hip_ref_rad = {1.25F, 0.75F};
  out.telemetry.knee_ref_rad = {1.5F, 0.1234F};
  out.telemetry.ankle_ref_rad = {0.25F, std::nanf("")};
  std::vector<int> refs_at_ms, state_at_ms, heartbeat_at_ms;
  for (int k = 0; k < 1000; ++k) {
    const std::vector<br::Payload> f = Build(&s, 5000U + 1000U * static_cast<uint64_t>(k), out);
    if (CountId(f, br::kTelemetryJointRefsId) == 1) refs_at_ms.push_back(k);
    if (CountId(f, br::kTelemetryStateId) == 1) state_at_ms.push_back(k);
    if (CountId(f, br::HeartbeatId(br::Node::kController)) == 1) heartbeat_at_ms.push_back(k);
    EXPECT_LE(CountId(f, br::kTelemetryJointRefsId), 1);
    for (const br::Payload& p : f) {
      if (p.id != br::kTelemetryJointRefsId) continue;
      br::TelemetryJointRefs r;
      ASSERT_EQ(br::UnpackTelemetryJointRefs(p.id, p.data, p.dlc, &r), br::DecodeStatus::kOk);
      // the core's references within half a count of 2 mrad
      EXPECT_NEAR(r.ref_rad[JointIndex(kLeft, kHip)], 1.25F, 0.001F);
      EXPECT_NEAR(r.ref_rad[JointIndex(kLeft, kKnee)], 1.5F, 0.001F);
      EXPECT_NEAR(r.ref_rad[JointIndex(kLeft, kAnkle)], 0.25F, 0.001F);
      EXPECT_NEAR(r.ref_rad[JointIndex(kRight, kHip)], 0.75F, 0.001F);
      EXPECT_NEAR(r.ref_rad[JointIndex(kRight, kKnee)], 0.1234F, 0.001F);
      EXPECT_TRUE(r.ankle_valid[kLeft]);
      EXPECT_FALSE(r.ankle_valid[kRight]);  // NaN in the core: the ankle follows the COP
      EXPECT_TRUE(std::isnan(r.ref_rad[JointIndex(kRight, kAnkle)]));
    }
  }
  ASSERT_EQ(refs_at_ms.size(), 50U);
  ASSERT_EQ(state_at_ms.size(), 50U);
  for (size_t n = 0; n < 50; ++n) {
    EXPECT_EQ(refs_at_ms[n], 10 + 20 * static_cast<int>(n));
    EXPECT_EQ(state_at_ms[n], 20 * static_cast<int>(n));
  }
  EXPECT_EQ(heartbeat_at_ms, (std::vector<int>{0, 100, 200, 300, 400, 500, 600, 700, 800, 900}));
}

TEST(OutputScheduler, ATimerDueInASkippedPeriodGoesOutOnceInTheNextPeriod) {
  // periods at t0 = 0, then 2.5 ms steps: a 10 ms offset falls between periods (due at
  // 10 ms, period 7.5 is before, 10.0 on it); a jump over two cycles sends it once
  OutputScheduler s;
  std::vector<uint64_t> sent_us;
  std::vector<uint64_t> times;
  for (uint64_t t = 0; t <= 50000; t += 2500) times.push_back(t);
  times.push_back(120000);  // 70 ms with no period (a stall)
  times.push_back(121000);
  times.push_back(130000);
  for (uint64_t t : times) {
    if (CountId(Build(&s, t, Outputs{}), br::kTelemetryJointRefsId) == 1) sent_us.push_back(t);
  }
  // due 10, 30, 50 ms -> sent then; 70, 90, 110 ms missed -> once at 120 ms; next due 130 ms
  EXPECT_EQ(sent_us, (std::vector<uint64_t>{10000, 30000, 50000, 120000, 130000}));
}

TEST(OutputScheduler, BootUpHeartbeatComesFirstAndTheCounterContinues) {
  OutputScheduler s;
  br::Payload boot[kMaxFramesPerPeriod];
  ASSERT_EQ(s.BuildBoot(boot), 1U);
  br::CounterTracker rx;
  rx.max_step = 1;
  br::Heartbeat hb;
  br::Node node{};
  ASSERT_EQ(br::UnpackHeartbeat(boot[0].id, boot[0].data, boot[0].dlc, &hb, &node, &rx),
            br::DecodeStatus::kOk);
  EXPECT_EQ(hb.state, br::NodeState::kBoot);
  for (const br::Payload& p : Build(&s, 0, Outputs{})) {
    if (p.id != br::HeartbeatId(br::Node::kController)) continue;
    ASSERT_EQ(br::UnpackHeartbeat(p.id, p.data, p.dlc, &hb, &node, &rx), br::DecodeStatus::kOk);
    EXPECT_EQ(hb.state, br::NodeState::kOperational);
  }
}

TEST(OutputScheduler, HeartbeatSaysFaultWhileAFaultIsLatched) {
  OutputScheduler s;
  Outputs out;
  out.telemetry.fault_bits = kFaultShoeTimeout;
  for (const br::Payload& p : Build(&s, 0, out)) {
    if (p.id != br::HeartbeatId(br::Node::kController)) continue;
    br::Heartbeat hb;
    br::Node node = br::Node::kMonitor;
    ASSERT_EQ(br::UnpackHeartbeat(p.id, p.data, p.dlc, &hb, &node), br::DecodeStatus::kOk);
    EXPECT_EQ(hb.state, br::NodeState::kFault);
    EXPECT_EQ(node, br::Node::kController);
  }
}

TEST(OutputScheduler, EmergencyOnAFaultChangeRespectsThe20msInhibitTime) {
  OutputScheduler s;
  Outputs out;
  std::vector<uint64_t> sent_at;
  std::vector<uint32_t> sent_bits;
  for (uint64_t t = 0; t < 100000; t += 1000) {
    // faults: none, then unit timeout at 10 ms, shoe timeout added at 15 ms
    out.telemetry.fault_bits =
        (t >= 10000 ? kFaultUnitTimeout : 0U) | (t >= 15000 ? kFaultShoeTimeout : 0U);
    for (const br::Payload& p : Build(&s, t, out)) {
      if (p.id != br::kControllerEmergencyId) continue;
      br::ControllerEmergency e;
      ASSERT_EQ(br::UnpackControllerEmergency(p.id, p.data, p.dlc, &e), br::DecodeStatus::kOk);
      sent_at.push_back(t);
      sent_bits.push_back(e.fault_bits);
    }
  }
  // the first change at once, the second when the inhibit time is over (10 + 20 ms)
  ASSERT_EQ(sent_at.size(), 2U);
  EXPECT_EQ(sent_at[0], 10000U);
  EXPECT_EQ(sent_bits[0], kFaultUnitTimeout);
  EXPECT_EQ(sent_at[1], 30000U);
  EXPECT_EQ(sent_bits[1], kFaultUnitTimeout | kFaultShoeTimeout);
}

TEST(OutputScheduler, StopBatchDisablesEveryUnitAndContinuesTheCounters) {
  OutputScheduler s;
  Outputs out;
  out.enable = {true, true, true, true, true, true};
  out.torque_cmd_Nm = {10, 10, 10, 10, 10, 10};
  (void)Build(&s, 0, out);
  (void)Build(&s, 1000, out);
  br::Payload p[kMaxFramesPerPeriod];
  const size_t n = s.BuildStop(2000, kFaultEstop, p);
  int commands = 0;
  bool emergency = false, stopped = false;
  for (size_t i = 0; i < n; ++i) {
    if (p[i].id == br::TorqueCommandId(0) || p[i].id == br::TorqueCommandId(1)) {
      br::TorqueCommand cmd;
      int side = 0;
      ASSERT_EQ(br::UnpackTorqueCommand(p[i].id, p[i].data, p[i].dlc, &cmd, &side),
                br::DecodeStatus::kOk);
      EXPECT_EQ(cmd.alive_counter, 2);
      for (int j = 0; j < kJointsPerLeg; ++j) {
        EXPECT_FALSE(cmd.enable[j]);
        EXPECT_EQ(cmd.torque_Nm[j], 0.0F);
      }
      ++commands;
    }
    if (p[i].id == br::kControllerEmergencyId) emergency = true;
    if (p[i].id == br::HeartbeatId(br::Node::kController)) {
      br::Heartbeat hb;
      br::Node node{};
      ASSERT_EQ(br::UnpackHeartbeat(p[i].id, p[i].data, p[i].dlc, &hb, &node),
                br::DecodeStatus::kOk);
      stopped = hb.state == br::NodeState::kStopped;
    }
  }
  EXPECT_EQ(commands, 2);
  EXPECT_TRUE(emergency);
  EXPECT_TRUE(stopped);
}

}  // namespace
}  // namespace halemu::fw
