// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/fw/step_context.hpp"

/// Partial torque loss seen in the achieved motion (issue 21; docs/safety.md, bit 25, the
/// second channel): a unit whose current reads its command but whose joint does not get
/// the torque (a slipping transmission, a worn cable, a current sensor reading high). The
/// torque a joint actually receives is estimated from his motion through the firmware's own
/// model, quasi-statically: on his feet, the hip and knee carry the model's gravity torque
/// (15)-(17) of their leg's share of him (the knee minus the suit's spring), the ankle the
/// floor's moment about it, -F x_cop of its own foot (foot statics). Only the hips are
/// judged (motion_torque.cpp says why not the knees and ankles). Support the model does
/// not know of (the bars, the seat's edge) makes the estimate too high and can only hide a
/// loss, never invent one; what could invent one (model error against him, stops, tissue)
/// is the margin partial_torque_motion_margin_Nm.
namespace halemu::fw::step {

/// The torque each joint's motion says its unit delivers this period, N m (flexion
/// positive), and whether it is judged for that joint now (a hip, on his feet, the leg's
/// angles available). The estimate is not judged where `valid` is false.
struct MotionTorque {
  std::array<float, kNumJoints> torque_Nm{};
  std::array<bool, kNumJoints> valid{};
};

/// The model's estimate for this period (see the namespace comment).
MotionTorque MotionImpliedTorque(const Params& p, const Derived& d, const State& s);

/// Sets kFaultPartialTorque when an enabled unit under the firmware's control, commanded at
/// least partial_torque_min_Nm, has its joint receive less than (1 - partial_torque_fraction)
/// of the command minus partial_torque_motion_margin_Nm (both low-passed over
/// partial_torque_motion_filter_s), in the command's direction, for
/// partial_torque_motion_debounce_us. Off with partial_torque_motion. As the current's check
/// (CheckPartialTorque), the unit is kept working and not named in a mask. After it.
void CheckMotionTorque(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d);

}  // namespace halemu::fw::step
