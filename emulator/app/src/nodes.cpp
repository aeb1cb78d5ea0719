// SPDX-License-Identifier: MIT
#include "halemu/emu/app/nodes.hpp"

#include <cmath>

#include "halemu/bridge/protocol_frame.hpp"

namespace halemu::emu {
namespace {

uint8_t NextAlive(uint8_t* alive) {
  const uint8_t value = *alive;
  *alive = static_cast<uint8_t>((value + 1U) & 0x0FU);
  return value;
}

// a pack result the caller may send: in range, or saturated at the bus range
bool Sendable(bridge::PackStatus status) {
  return status == bridge::PackStatus::kOk || status == bridge::PackStatus::kClamped;
}

}  // namespace

// ---- power unit ----

void PowerUnitNodeAdapter::Reset() {
  last_seq_ = 0;
  alive_ = 0;
}

bool PowerUnitNodeAdapter::OnSync(const PowerUnitMeasurement& m, bridge::Payload* out) {
  // silent without a new sample
  if (m.seq == 0 || m.seq == last_seq_) return false;
  bridge::PowerUnitStatus s;
  s.pot_counts = m.pot_counts;
  s.current_A = static_cast<float>(m.current_A);
  s.torque_estimate_Nm = static_cast<float>(m.torque_estimate_Nm);
  s.enabled = m.enabled;
  s.fault_code = static_cast<uint8_t>(m.fault);
  s.alive_counter = alive_;
  if (!Sendable(bridge::PackPowerUnitStatus(index_, s, out))) return false;
  last_seq_ = m.seq;
  NextAlive(&alive_);
  return true;
}

// ---- shoe ----

void ShoeNodeAdapter::Reset() {
  last_seq_ = 0;
  alive_ = 0;
}

bool ShoeNodeAdapter::OnSync(uint8_t counter, const ShoeMeasurement& m, bridge::Payload* out) {
  if ((counter & 1U) != 0 || m.seq == 0 || m.seq == last_seq_) return false;
  bridge::ShoeFrf f;
  for (int p = 0; p < 3; ++p) f.frf_N[p] = static_cast<float>(m.frf_N[p]);
  f.airbag_kg = static_cast<float>(m.airbag_kg);
  f.fault_code = 0;
  f.alive_counter = alive_;
  if (!Sendable(bridge::PackShoeFrf(side_, f, out))) return false;
  last_seq_ = m.seq;
  NextAlive(&alive_);
  return true;
}

// ---- accelerometer ----

void AccelNodeAdapter::Reset() {
  last_seq_ = 0;
  alive_ = 0;
}

bool AccelNodeAdapter::OnSync(uint8_t counter, const AccelMeasurement& m, bridge::Payload* out) {
  if ((counter & 1U) != 0 || m.seq == 0 || m.seq == last_seq_) return false;
  bridge::Accelerometer a;
  for (int i = 0; i < 3; ++i)
    a.specific_force_mps2[i] = static_cast<float>(m.specific_force_mps2[i]);
  a.fault_code = 0;
  a.alive_counter = alive_;
  if (!Sendable(bridge::PackAccelerometer(a, out))) return false;
  last_seq_ = m.seq;
  NextAlive(&alive_);
  return true;
}

// ---- e-stop panel ----

void EstopPanel::Reset() {
  pressed_ = false;
  restart_ = false;
  changed_ = false;
  sent_any_ = false;
  last_sent_us_ = 0;
  next_due_us_ = 0;
  alive_ = 0;
}

void EstopPanel::SetButtons(bool estop_pressed, bool restart_request) {
  if (estop_pressed != pressed_ || restart_request != restart_) changed_ = true;
  pressed_ = estop_pressed;
  restart_ = restart_request;
}

bool EstopPanel::Poll(uint64_t t_us, bridge::Payload* out) {
  // timer due, or a change once the inhibit time has passed
  const bool timer = t_us >= next_due_us_;
  const bool change = changed_ && (!sent_any_ || t_us >= last_sent_us_ + kMinIntervalUs);
  if (!timer && !change) return false;
  bridge::EstopStatus s;
  s.pressed = pressed_;
  s.restart_request = restart_;
  s.alive_counter = alive_;
  if (!Sendable(bridge::PackEstop(s, out))) return false;
  NextAlive(&alive_);
  changed_ = false;
  sent_any_ = true;
  last_sent_us_ = t_us;
  // the timer restarts at each transmission
  next_due_us_ = t_us + kCycleUs;
  return true;
}

// ---- heartbeats ----

void HeartbeatTimer::Reset() {
  next_due_us_ = phase_us_;
  alive_ = 0;
}

bool HeartbeatTimer::Poll(uint64_t t_us, bridge::Payload* out) {
  if (t_us < next_due_us_) return false;
  bridge::Heartbeat h;
  h.state = bridge::NodeState::kOperational;
  h.alive_counter = alive_;
  if (!Sendable(bridge::PackHeartbeat(node_, h, out))) return false;
  NextAlive(&alive_);
  while (next_due_us_ <= t_us) next_due_us_ += kCycleUs;
  return true;
}

// ---- torque commands ----

void TorqueCommandReceiver::Reset() {
  trackers_ = {};
  stats_ = {};
}

bool TorqueCommandReceiver::IsTorqueCommand(const bridge::Frame& frame) {
  return bridge::IsProtocolCandidate(frame) &&
         (frame.id == bridge::TorqueCommandId(0) || frame.id == bridge::TorqueCommandId(1));
}

bridge::DecodeStatus TorqueCommandReceiver::Receive(const bridge::Frame& frame, int* side,
                                                    std::array<PowerUnitCommand, 3>* commands) {
  if (!IsTorqueCommand(frame)) return bridge::DecodeStatus::kUnknownId;
  const int leg = static_cast<int>(frame.id - bridge::kTorqueCommandBaseId);
  bridge::TorqueCommand c;
  int decoded_side = leg;
  const bridge::DecodeStatus status = bridge::UnpackTorqueCommand(
      frame.id, frame.data, frame.len, &c, &decoded_side, &trackers_[leg]);
  CommandStats& st = stats_[leg];
  // a real drive drops what fails any check and keeps its last command
  switch (status) {
    case bridge::DecodeStatus::kOk:
      break;
    case bridge::DecodeStatus::kWrongDlc:
      ++st.dropped_dlc;
      return status;
    case bridge::DecodeStatus::kE2eFailed:
      ++st.dropped_e2e;
      return status;
    case bridge::DecodeStatus::kOutOfRange:
      ++st.dropped_range;
      return status;
    case bridge::DecodeStatus::kCounterRepeated:
    case bridge::DecodeStatus::kCounterJump:
      ++st.dropped_counter;
      return status;
    default:
      return status;
  }
  ++st.accepted;
  *side = decoded_side;
  for (int j = 0; j < 3; ++j) {
    (*commands)[j].torque_Nm = static_cast<double>(c.torque_Nm[j]);
    (*commands)[j].enable = c.enable[j];
  }
  return status;
}

// ---- patient monitor ----

void PatientMonitorNode::Reset() {
  view_ = TelemetryView{};
  rejected_ = 0;
}

bool PatientMonitorNode::IsTelemetry(const bridge::Frame& frame) {
  return bridge::IsProtocolCandidate(frame) && frame.id >= bridge::kTelemetryStateId &&
         frame.id <= bridge::kTelemetryJointRefsId;
}

bridge::DecodeStatus PatientMonitorNode::Receive(const bridge::Frame& frame) {
  bridge::DecodeStatus status = bridge::DecodeStatus::kUnknownId;
  if (frame.id == bridge::kTelemetryStateId) {
    bridge::TelemetryState s;
    status = bridge::UnpackTelemetryState(frame.id, frame.data, frame.len, &s);
    if (status == bridge::DecodeStatus::kOk) {
      view_.has_state = true;
      view_.phase = s.phase;
      view_.reaction = s.reaction;
      view_.fault_bits = s.fault_bits;
      view_.x_cop_m = static_cast<double>(s.cop_x_m);
      view_.cop_pct = static_cast<double>(s.cop_pct);
    }
  } else if (frame.id == bridge::kTelemetryJointsLeftId) {
    bridge::TelemetryJointsLeft l;
    status = bridge::UnpackTelemetryJointsLeft(frame.id, frame.data, frame.len, &l);
    if (status == bridge::DecodeStatus::kOk) {
      for (int j = 0; j < 3; ++j) view_.theta_rad[j] = static_cast<double>(l.joint_angle_rad[j]);
      view_.trunk_angle_rad = static_cast<double>(l.trunk_angle_rad);
    }
  } else if (frame.id == bridge::kTelemetryJointsRightId) {
    bridge::TelemetryJointsRight r;
    status = bridge::UnpackTelemetryJointsRight(frame.id, frame.data, frame.len, &r);
    if (status == bridge::DecodeStatus::kOk) {
      for (int j = 0; j < 3; ++j) {
        view_.theta_rad[3 + j] = static_cast<double>(r.joint_angle_rad[j]);
      }
      view_.cop_ref_x_m = static_cast<double>(r.cop_ref_x_m);
    }
  } else if (frame.id == bridge::kTelemetryJointRefsId) {
    bridge::TelemetryJointRefs refs;
    status = bridge::UnpackTelemetryJointRefs(frame.id, frame.data, frame.len, &refs);
    if (status == bridge::DecodeStatus::kOk) {
      for (int i = 0; i < 6; ++i) view_.theta_ref_rad[i] = static_cast<double>(refs.ref_rad[i]);
    }
  }
  if (status != bridge::DecodeStatus::kOk) ++rejected_;
  return status;
}

MonitorDisplay PatientMonitorNode::Display() const {
  MonitorDisplay d;
  if (!view_.has_state) return d;
  d.valid = true;
  d.phase = view_.phase;
  d.x_cop_m = view_.x_cop_m;
  d.cop_pct = view_.cop_pct;
  return d;
}

}  // namespace halemu::emu
