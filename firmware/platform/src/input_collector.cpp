// SPDX-License-Identifier: MIT
#include "halemu/fw/platform/input_collector.hpp"

#include <limits>

#include "halemu/bridge/protocol_frame.hpp"

namespace halemu::fw {
namespace {

namespace br = halemu::bridge;

// age of a sample, saturated to the 32-bit field; "never received" counts from the start
uint32_t AgeUs(const NodeRecord& rec, uint64_t t_us, uint64_t first_t_us) {
  const uint64_t since = rec.has_sample ? rec.sample_t_us : first_t_us;
  if (t_us <= since) return 0;
  const uint64_t age = t_us - since;
  return age > std::numeric_limits<uint32_t>::max() ? std::numeric_limits<uint32_t>::max()
                                                    : static_cast<uint32_t>(age);
}

}  // namespace

InputCollector::InputCollector(CollectorOptions options) : options_(options) {}

void InputCollector::BeginPeriod(uint64_t t_us, uint8_t sync_counter) {
  // the time base starts with the first period (ages of never-heard nodes count from here)
  if (!started_) {
    started_ = true;
    first_t_us_ = t_us;
  }
  slow_expected_ = (sync_counter % 2U) == 0U;
  // what this period's SYNC schedules, and what is worth waiting for
  // (a frame that came between periods is a sample for this period, but not its answer to
  // this SYNC: it does not end the wait)
  auto schedule = [](NodeRecord* rec, bool scheduled) {
    rec->arrived = false;
    rec->scheduled = scheduled;
    rec->expected = scheduled && !rec->missed_last;
  };
  for (NodeRecord& rec : power_unit_) schedule(&rec, true);
  for (NodeRecord& rec : shoe_) schedule(&rec, slow_expected_);
  schedule(&accel_, slow_expected_);
  schedule(&estop_, false);
}

void InputCollector::Reject(NodeRecord* rec, br::DecodeStatus status) {
  rec->arrived = true;
  rec->missed_last = false;
  rec->comm_error = true;
  rec->last_reject = status;
  ++rec->rejected_total;
}

void InputCollector::Accept(NodeRecord* rec, uint64_t arrival_t_us) {
  rec->arrived = true;
  rec->missed_last = false;
  rec->fresh = true;
  rec->has_sample = true;
  rec->sample_t_us = arrival_t_us;
  ++rec->accepted_total;
}

FrameResult InputCollector::OnFrame(const br::Frame& frame, uint64_t arrival_t_us) {
  FrameResult r;
  // error frames and non-protocol frames never reach the codec
  if (frame.IsError()) {
    r.source = FrameSource::kErrorFrame;
    return r;
  }
  const br::MessageDef* def = br::IsProtocolCandidate(frame) ? br::FindMessage(frame.id) : nullptr;
  if (def == nullptr) {
    r.source = FrameSource::kUnknown;
    r.status = br::DecodeStatus::kUnknownId;
    ++unknown_frames_;
    return r;
  }
  r.instance = def->instance;

  // dispatch on the layout; each Unpack checks DLC, E2E (data ID), ranges and the counter
  switch (def->kind) {
    case br::MessageKind::kPowerUnitStatus: {
      r.source = FrameSource::kPowerUnit;
      br::PowerUnitStatus msg;
      int index = 0;
      NodeRecord& rec = power_unit_[def->instance];
      r.status =
          br::UnpackPowerUnitStatus(frame.id, frame.data, frame.len, &msg, &index, &rec.counter);
      if (r.status == br::DecodeStatus::kOk) {
        pu_sample_[def->instance] = msg;
        Accept(&rec, arrival_t_us);
        r.accepted = true;
      } else {
        Reject(&rec, r.status);
      }
      return r;
    }
    case br::MessageKind::kShoeFrf: {
      r.source = FrameSource::kShoe;
      br::ShoeFrf msg;
      int side = 0;
      NodeRecord& rec = shoe_[def->instance];
      r.status = br::UnpackShoeFrf(frame.id, frame.data, frame.len, &msg, &side, &rec.counter);
      if (r.status == br::DecodeStatus::kOk) {
        // a node that reports its own fault sends no valid measurement (it ages out)
        rec.fault_code = msg.fault_code;
        if (msg.fault_code == 0) {
          shoe_sample_[def->instance] = msg;
          Accept(&rec, arrival_t_us);
          r.accepted = true;
        } else {
          rec.arrived = true;
          rec.missed_last = false;
        }
      } else {
        Reject(&rec, r.status);
      }
      return r;
    }
    case br::MessageKind::kAccelerometer: {
      r.source = FrameSource::kAccel;
      br::Accelerometer msg;
      r.status = br::UnpackAccelerometer(frame.id, frame.data, frame.len, &msg, &accel_.counter);
      if (r.status == br::DecodeStatus::kOk) {
        accel_.fault_code = msg.fault_code;
        if (msg.fault_code == 0) {
          accel_sample_ = msg;
          Accept(&accel_, arrival_t_us);
          r.accepted = true;
        } else {
          accel_.arrived = true;
          accel_.missed_last = false;
        }
      } else {
        Reject(&accel_, r.status);
      }
      return r;
    }
    case br::MessageKind::kEstop: {
      r.source = FrameSource::kEstop;
      br::EstopStatus msg;
      r.status = br::UnpackEstop(frame.id, frame.data, frame.len, &msg, &estop_.counter);
      if (r.status == br::DecodeStatus::kOk) {
        estop_sample_ = msg;
        Accept(&estop_, arrival_t_us);
        r.accepted = true;
      } else {
        Reject(&estop_, r.status);
      }
      return r;
    }
    case br::MessageKind::kSync: {
      r.source = FrameSource::kSync;
      br::Sync msg;
      r.status = br::UnpackSync(frame.id, frame.data, frame.len, &msg);
      if (r.status == br::DecodeStatus::kOk) r.sync_counter = msg.counter;
      return r;
    }
    case br::MessageKind::kNodeEmergency: {
      r.source = FrameSource::kNodeEmergency;
      br::NodeEmergency msg;
      br::Node node = br::Node::kController;
      r.status = br::UnpackNodeEmergency(frame.id, frame.data, frame.len, &msg, &node,
                                         &emergency_counter_[def->instance]);
      r.instance = static_cast<int>(def->instance);
      if (r.status == br::DecodeStatus::kOk) {
        r.node_fault_active = msg.fault_active;
        r.node_fault_code = msg.fault_code;
      }
      return r;
    }
    case br::MessageKind::kHeartbeat: {
      br::Heartbeat msg;
      br::Node node = br::Node::kController;
      if (def->instance == static_cast<uint8_t>(br::Node::kController)) {
        // our own heartbeat identifier from someone else
        r.source = FrameSource::kForeign;
        ++foreign_frames_;
        return r;
      }
      r.source = FrameSource::kHeartbeat;
      r.status = br::UnpackHeartbeat(frame.id, frame.data, frame.len, &msg, &node,
                                     &heartbeat_counter_[def->instance]);
      return r;
    }
    case br::MessageKind::kControllerEmergency:
    case br::MessageKind::kTorqueCommand:
    case br::MessageKind::kTelemetryState:
    case br::MessageKind::kTelemetryJointsLeft:
    case br::MessageKind::kTelemetryJointsRight:
    case br::MessageKind::kTelemetryJointRefs:
      r.source = FrameSource::kForeign;
      ++foreign_frames_;
      return r;
  }
  r.source = FrameSource::kUnknown;
  r.status = br::DecodeStatus::kUnknownId;
  ++unknown_frames_;
  return r;
}

bool InputCollector::AllExpectedArrived() const { return MissingExpected() == 0; }

uint16_t InputCollector::MissingExpected() const {
  uint16_t missing = 0;
  auto check = [&missing](const NodeRecord& rec, br::Node node) {
    if (rec.expected && !rec.arrived) missing = static_cast<uint16_t>(missing | br::NodeBit(node));
  };
  for (int j = 0; j < kNumJoints; ++j) check(power_unit_[j], br::PowerUnitNode(j));
  for (int s = 0; s < kNumSides; ++s) check(shoe_[s], br::ShoeNode(s));
  check(accel_, br::Node::kAccel);
  return missing;
}

void InputCollector::Fill(uint64_t t_us, Inputs* in) const {
  in->t_us = t_us;
  // power units: the last valid sample, with its freshness and age
  for (int j = 0; j < kNumJoints; ++j) {
    const NodeRecord& rec = power_unit_[j];
    const br::PowerUnitStatus& s = pu_sample_[j];
    PowerUnitInput& u = in->power_unit[j];
    u.pot_counts = s.pot_counts;
    u.current_A = s.current_A;
    u.status.enabled = s.enabled;
    u.status.fault_code = s.fault_code;
    u.fresh = rec.fresh;
    u.comm_error = rec.comm_error;
    u.age_us = AgeUs(rec, t_us, first_t_us_);
  }
  // shoes
  for (int side = 0; side < kNumSides; ++side) {
    const NodeRecord& rec = shoe_[side];
    const br::ShoeFrf& s = shoe_sample_[side];
    ShoeInput& sh = in->shoe[side];
    for (int p = 0; p < kPadsPerShoe; ++p) sh.frf_N[p] = s.frf_N[p];
    sh.airbag_kg = s.airbag_kg;
    sh.fresh = rec.fresh;
    sh.comm_error = rec.comm_error;
    sh.age_us = AgeUs(rec, t_us, first_t_us_);
  }
  // accelerometer
  for (int k = 0; k < 3; ++k)
    in->accel.specific_force_mps2[k] = accel_sample_.specific_force_mps2[k];
  in->accel.fresh = accel_.fresh;
  in->accel.comm_error = accel_.comm_error;
  in->accel.age_us = AgeUs(accel_, t_us, first_t_us_);

  // e-stop: the panel's button, or its silence (a lost safety input reads as pressed)
  const bool panel_silent =
      options_.estop_timeout_us > 0 && AgeUs(estop_, t_us, first_t_us_) > options_.estop_timeout_us;
  in->estop = panel_silent || (estop_.has_sample && estop_sample_.pressed);
  in->estop_silent = panel_silent;
  in->restart_request = !panel_silent && estop_.has_sample && estop_sample_.restart_request;
}

void InputCollector::EndPeriod() {
  // fresh / comm_error / arrival describe one period only
  auto clear = [](NodeRecord* rec) {
    if (rec->scheduled) rec->missed_last = !rec->arrived;
    rec->scheduled = false;
    rec->expected = false;
    rec->fresh = false;
    rec->comm_error = false;
    rec->arrived = false;
  };
  for (NodeRecord& rec : power_unit_) clear(&rec);
  for (NodeRecord& rec : shoe_) clear(&rec);
  clear(&accel_);
  clear(&estop_);
}

}  // namespace halemu::fw
