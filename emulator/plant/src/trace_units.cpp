// SPDX-License-Identifier: MIT
// The units, frames and signs of trace.csv's columns (docs/conventions.md, "Frames, signs,
// units"; docs/devices.md, "Recorder and trace.csv"), in TraceCsvHeader()'s order.
#include "halemu/emu/trace_units.hpp"

#include "halemu/emu/scenario.hpp"
#include "halemu/emu/wearer_body.hpp"

namespace halemu::emu {

namespace {

const char* const kSideName[2] = {"l", "r"};
const char* const kSideWord[2] = {"left", "right"};
const char* const kPadName[3] = {"toe", "ball", "heel"};

// the flexion direction of each joint, in words (joint 0 hip, 1 knee, 2 ankle)
const char* const kFlexion[3] = {"hip flexion", "knee flexion", "ankle dorsiflexion"};

}  // namespace

std::vector<TraceColumnUnit> TraceColumnUnits() {
  std::vector<TraceColumnUnit> u;
  const auto add = [&u](std::string column, const char* unit, std::string frame, std::string sign,
                        const char* source, std::string description) {
    u.push_back({std::move(column), unit, std::move(frame), std::move(sign), source,
                 std::move(description)});
  };
  const std::string world =
      "world (x forward, y left, z up; origin on the floor below the "
      "ankle axes' start position)";
  add("t", "s", "run clock", "time since the run's start (simulated in lockstep)", "run",
      "end of this control period");
  add("phase", "enum", "-", "0 sitting, 1 sit-to-stand, 2 standing, 3 stand-to-sit, 4 seating",
      "firmware", "TELEMETRY_STATE.PHASE as last shown");

  // the joints: four columns each, joints hip, knee, ankle, sides l, r
  for (int j = 0; j < 3; ++j) {
    for (int side = 0; side < 2; ++side) {
      const std::string js = std::string(JointName(j)) + "_" + kSideName[side];
      const std::string frame = std::string("joint ") + js + " (relative angle, zero upright)";
      const std::string flex = std::string(kFlexion[j]) + " positive";
      const std::string torque_sign =
          std::string("on the distal segment, in the ") + kFlexion[j] + " direction positive";
      add("theta_" + js + "_true", "rad", frame, flex, "truth", "joint angle");
      add("theta_" + js + "_meas", "rad", frame, flex, "firmware",
          "the firmware's joint angle (TELEMETRY_JOINTS_" + std::string(side ? "R" : "L") + ")");
      add("tau_" + js + "_cmd", "N m", frame, torque_sign, "device",
          "torque the power unit was commanded (TORQUE_CMD)");
      add("tau_" + js + "_applied", "N m", frame, torque_sign, "device",
          "torque the power unit's motor model applied");
    }
  }
  const std::string ankle = "x from the mean ankle axis of the loaded feet, world orientation";
  add("x_cop_true", "m", ankle, "forward", "truth", "centre of pressure of both feet");
  add("x_cop_meas", "m", ankle, "forward", "firmware", "the firmware's COP (TELEMETRY_STATE)");
  add("cop_pct", "%", "foot: 0 % at the heel pad, 100 % at the toe pad", "toward the toe",
      "firmware", "the firmware's COP as a fraction of the pad span");
  for (int side = 0; side < 2; ++side) {
    for (int p = 0; p < 3; ++p) {
      add(std::string("frf_") + kPadName[p] + "_" + kSideName[side], "N",
          "normal of the pad (shoe sole)", "compression (>= 0, saturates at 1000 N)", "device",
          std::string("measured ") + kPadName[p] + " pad force, " + kSideWord[side] + " shoe");
    }
  }
  add("trunk_angle", "rad", "pitch of the pelvis / trunk link from the vertical, about world +y",
      "forward tilt", "truth", "trunk (HAT) angle");
  add("seat_force", "N", world, "up (the chair pushing the body up)", "truth",
      "vertical force of the chair on the body");
  add("hoist_force", "N", "along the sling", "tension (>= 0)", "truth", "hoist sling tension");
  add("com_x", "m", world, "forward", "truth", "whole-body centre of mass, x");
  add("com_z", "m", world, "up", "truth", "whole-body centre of mass, z");
  add("bus_load", "1", "-", "fraction of the control period the bus was busy (0..1)", "bus",
      "bus occupancy, timing model");
  for (int side = 0; side < 2; ++side) {
    for (int p = 0; p < 3; ++p) {
      add(std::string("frf_") + kPadName[p] + "_" + kSideName[side] + "_true", "N",
          "normal of the pad (shoe sole)", "compression (>= 0)", "truth",
          std::string("true ") + kPadName[p] + " pad normal force, " + kSideWord[side] + " foot");
    }
  }
  add("cop_pct_true", "%", "foot: 0 % at the heel pad, 100 % at the toe pad", "toward the toe",
      "truth", "true COP as a fraction of the pad span");
  add("pelvis_z", "m", world, "up", "truth", "height of the pelvis link origin (mid-hip point)");
  add("arm_fx", "N", world, "forward (on the trunk)", "truth",
      "the arms' force on the trunk at the shoulders, x");
  add("arm_fz", "N", world, "up (on the trunk)", "truth",
      "the arms' force on the trunk at the shoulders, z");
  add("arm_my", "N m", "about world +y", "pitching the trunk forward", "truth",
      "the arms' pitch moment on the trunk");
  const std::string box = "accelerometer box (x forward, y left, z up when upright)";
  add("accel_x_meas", "m/s^2", box, "specific force along the box x (upright at rest: 0)", "device",
      "measured specific force, x");
  add("accel_z_meas", "m/s^2", box, "specific force along the box z (upright at rest: +9.81)",
      "device", "measured specific force, z");
  add("airbag_l", "kg", "shoe air bag, left", "weight above the sole (>= 0)", "device",
      "air-bag weight, left shoe");
  add("airbag_r", "kg", "shoe air bag, right", "weight above the sole (>= 0)", "device",
      "air-bag weight, right shoe");
  add("trunk_angle_meas", "rad", "pitch of the trunk from the vertical", "forward tilt", "firmware",
      "the firmware's trunk angle (TELEMETRY_JOINTS_L.TRUNK_ANGLE)");
  add("cop_ref_x_meas", "m", ankle, "forward", "firmware",
      "the firmware's COP reference (TELEMETRY_JOINTS_R.COP_REF_X)");
  add("fault_bits", "bits", "-",
      "bit n set = fault n latched (docs/safety.md), written as an integer", "firmware",
      "TELEMETRY_STATE.FAULT_BITS");
  add("reaction", "enum", "-", "the supervisor's reaction code (docs/safety.md)", "firmware",
      "TELEMETRY_STATE.REACTION");
  for (int j = 0; j < 3; ++j) {
    for (int side = 0; side < 2; ++side) {
      const std::string js = std::string(JointName(j)) + "_" + kSideName[side];
      add("theta_" + js + "_ref", "rad",
          std::string("joint ") + js + " (relative angle, zero upright)",
          std::string(kFlexion[j]) + " positive", "firmware",
          "the firmware's joint reference (TELEMETRY_JOINT_REFS)");
    }
  }
  // the medio-lateral signals (issue 18; docs/outputs.md, "The medio-lateral columns")
  const std::string mid = "y from the mid-point of the two ankle axes, world orientation";
  add("y_cop_true", "m", mid, "to his left", "truth",
      "medio-lateral centre of pressure of both feet (the planar body's pads have a y too)");
  add("y_cop_meas", "m", mid, "to his left", "device",
      "medio-lateral COP from the measured FRF readings at the pads' positions (the firmware "
      "forms only the A-P one)");
  add("com_y", "m", world, "to his left", "truth", "whole-body centre of mass, y");
  add("pelvis_roll", "rad", "pelvis link, Z-Y-X decomposition, about its forward axis",
      "raising his left side (leaning to his right); 0 on the planar body", "truth",
      "pelvis (trunk) roll");
  add("pelvis_yaw", "rad", "pelvis link, Z-Y-X decomposition, about world +z",
      "turning to his left; 0 on the planar body", "truth", "pelvis (trunk) yaw");
  for (int side = 0; side < 2; ++side) {
    for (const char* axis : {"x", "y", "z"}) {
      add(std::string("hand_") + kSideName[side] + "_f" + axis, "N", world,
          std::string("along world +") + axis + " (the bar's force on him)", "truth",
          std::string(kSideWord[side]) + " hand's bar force: x, z the patient's share of "
          "arm_fx / arm_fz; y the bar holding his hand sideways (3-D body; 0 on the planar)");
    }
  }
  const char* const kPassiveSign[kNumTracedPassive] = {
      "abduction positive", "internal rotation positive", "inversion positive",
      "shoulder flexion positive", "elbow flexion positive"};
  for (int n = 0; n < kNumTracedPassive; ++n) {
    for (int side = 0; side < 2; ++side) {
      const std::string js = std::string(kTracedPassiveNames[n]) + "_" + kSideName[side];
      add("theta_" + js + "_true", "rad", "passive joint " + js + " of the 3-D body (zero upright)",
          std::string(kPassiveSign[n]) + "; 0 on the planar body (no such joint)", "truth",
          "passive joint angle");
    }
  }
  return u;
}

}  // namespace halemu::emu
