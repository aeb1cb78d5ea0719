// SPDX-License-Identifier: MIT
#include "halemu/fw/platform/output_scheduler.hpp"

#include <cmath>

namespace halemu::fw {
namespace {

namespace br = halemu::bridge;

uint8_t Next4(uint8_t* counter) {
  const uint8_t c = *counter;
  *counter = static_cast<uint8_t>((c + 1U) & 0x0FU);
  return c;
}

}  // namespace

void OutputScheduler::AddTorque(int side, const Outputs* out, br::Payload* payloads, size_t* n) {
  br::TorqueCommand cmd;
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const int idx = JointIndex(side, j);
    // a non-finite command (never from a healthy core) goes out as a disabled zero
    const bool ok = out != nullptr && std::isfinite(out->torque_cmd_Nm[idx]);
    cmd.torque_Nm[j] = ok ? out->torque_cmd_Nm[idx] : 0.0F;
    cmd.enable[j] = ok && out->enable[idx];
  }
  cmd.alive_counter = Next4(&torque_counter_[side]);
  // torques beyond the frame's +-100 N m are saturated by the codec (kClamped); the core
  // limits them to the units' ratings (<= 70 N m) long before
  (void)br::PackTorqueCommand(side, cmd, &payloads[*n]);
  ++*n;
  ++command_frames_;
}

void OutputScheduler::AddEmergency(uint64_t t_us, uint32_t fault_bits, br::Payload* payloads,
                                   size_t* n) {
  br::ControllerEmergency msg;
  msg.fault_bits = fault_bits;
  msg.alive_counter = Next4(&emergency_counter_);
  (void)br::PackControllerEmergency(msg, &payloads[*n]);
  ++*n;
  emergency_sent_ = true;
  last_emergency_us_ = t_us;
  sent_fault_bits_ = fault_bits;
}

void OutputScheduler::AddHeartbeat(br::NodeState state, br::Payload* payloads, size_t* n) {
  br::Heartbeat hb;
  hb.state = state;
  hb.alive_counter = Next4(&heartbeat_counter_);
  (void)br::PackHeartbeat(br::Node::kController, hb, &payloads[*n]);
  ++*n;
}

void OutputScheduler::AddTelemetry(uint32_t id, const Telemetry& tm, br::Payload* payloads,
                                   size_t* n) {
  switch (id) {
    case br::kTelemetryStateId: {
      br::TelemetryState st;
      st.phase = static_cast<uint8_t>(tm.phase);
      st.reaction = static_cast<uint8_t>(tm.reaction);
      st.fault_bits = tm.fault_bits;
      st.cop_x_m = tm.x_cop_m;
      st.cop_pct = tm.cop_pct;
      (void)br::PackTelemetryState(st, &payloads[*n]);
      break;
    }
    case br::kTelemetryJointsLeftId: {
      br::TelemetryJointsLeft jl;
      for (int j = 0; j < kJointsPerLeg; ++j)
        jl.joint_angle_rad[j] = tm.joint_angle_rad[JointIndex(kLeft, j)];
      jl.trunk_angle_rad = tm.trunk_angle_rad;
      (void)br::PackTelemetryJointsLeft(jl, &payloads[*n]);
      break;
    }
    case br::kTelemetryJointsRightId: {
      br::TelemetryJointsRight jr;
      for (int j = 0; j < kJointsPerLeg; ++j)
        jr.joint_angle_rad[j] = tm.joint_angle_rad[JointIndex(kRight, j)];
      jr.cop_ref_x_m = tm.cop_ref_m;
      (void)br::PackTelemetryJointsRight(jr, &payloads[*n]);
      break;
    }
    case br::kTelemetryJointRefsId: {
      // the core's references; an ankle without one (NaN: it follows the COP) is marked so
      br::TelemetryJointRefs refs;
      for (int side = 0; side < kNumSides; ++side) {
        refs.ref_rad[JointIndex(side, kHip)] = tm.hip_ref_rad[side];
        refs.ref_rad[JointIndex(side, kKnee)] = tm.knee_ref_rad[side];
        refs.ankle_valid[side] = std::isfinite(tm.ankle_ref_rad[side]);
        refs.ref_rad[JointIndex(side, kAnkle)] =
            refs.ankle_valid[side] ? tm.ankle_ref_rad[side] : 0.0F;
      }
      (void)br::PackTelemetryJointRefs(refs, &payloads[*n]);
      break;
    }
    default:
      return;
  }
  // a non-finite value packs nothing (dlc 0): the frame is skipped this time
  if (payloads[*n].dlc != 0) ++*n;
}

bool OutputScheduler::Due(size_t timer, uint64_t t_us) {
  const br::MessageDef* def = timer_def_[timer];
  if (def == nullptr || def->cycle_time_us == 0 || t_us < next_due_us_[timer]) return false;
  // the next due time after this period (skipped periods are not made up)
  while (next_due_us_[timer] <= t_us) next_due_us_[timer] += def->cycle_time_us;
  return true;
}

size_t OutputScheduler::BuildPeriod(uint64_t t_us, const Outputs& out, br::Payload* payloads) {
  size_t n = 0;
  const Telemetry& tm = out.telemetry;
  // the timers start now: each first due at its offset
  if (!started_) {
    started_ = true;
    for (size_t i = 0; i < kTimerMessageCount; ++i) {
      timer_def_[i] = br::FindMessage(kTimerMessageIds[i]);
      next_due_us_[i] = t_us + (timer_def_[i] != nullptr ? timer_def_[i]->cycle_offset_us : 0U);
    }
  }
  // emergency first (highest priority of ours): a change, once the inhibit time is over
  const bool inhibit_over = !emergency_sent_ || t_us >= last_emergency_us_ + kEmergencyInhibitUs;
  if (tm.fault_bits != sent_fault_bits_ && inhibit_over)
    AddEmergency(t_us, tm.fault_bits, payloads, &n);

  // the commands of this period, left then right
  AddTorque(kLeft, &out, payloads, &n);
  AddTorque(kRight, &out, payloads, &n);

  // the timer messages due: telemetry for the monitor, the heartbeat (FAULT while a fault
  // is latched)
  for (size_t i = 0; i < kTimerMessageCount; ++i) {
    if (!Due(i, t_us)) continue;
    if (kTimerMessageIds[i] == br::HeartbeatId(br::Node::kController)) {
      AddHeartbeat(tm.fault_bits != 0 ? br::NodeState::kFault : br::NodeState::kOperational,
                   payloads, &n);
    } else {
      AddTelemetry(kTimerMessageIds[i], tm, payloads, &n);
    }
  }
  return n;
}

size_t OutputScheduler::BuildBoot(br::Payload* payloads) {
  size_t n = 0;
  AddHeartbeat(br::NodeState::kBoot, payloads, &n);
  return n;
}

size_t OutputScheduler::BuildStop(uint64_t t_us, uint32_t fault_bits, br::Payload* payloads) {
  size_t n = 0;
  if (fault_bits != sent_fault_bits_) AddEmergency(t_us, fault_bits, payloads, &n);
  AddTorque(kLeft, nullptr, payloads, &n);
  AddTorque(kRight, nullptr, payloads, &n);
  AddHeartbeat(br::NodeState::kStopped, payloads, &n);
  return n;
}

}  // namespace halemu::fw
