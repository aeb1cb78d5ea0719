// SPDX-License-Identifier: MIT
// The scenario's `patient` section (docs/scenarios.md, "patient"): his capabilities and his
// behaviour script, read strictly.
#include "scenario_reader.hpp"

namespace halemu::emu::scenario_yaml {

namespace {

PatientAction ActionFromName(const std::string& a) {
  if (a == "lean_forward") return PatientAction::kLeanForward;
  if (a == "reach_forward") return PatientAction::kReachForward;
  if (a == "hold") return PatientAction::kHold;
  if (a == "follow") return PatientAction::kFollow;
  if (a == "unload") return PatientAction::kUnload;
  if (a == "pull_forward") return PatientAction::kPullForward;
  if (a == "push_cop_back") return PatientAction::kPushCopBack;
  if (a == "hold_bars") return PatientAction::kHoldBars;
  if (a == "release_bars") return PatientAction::kReleaseBars;
  return PatientAction::kRelax;
}

BehaviourStep ParseStep(const Source& src, StrictMap s) {
  BehaviourStep step;
  step.line = s.Mark().is_null() ? 0 : s.Mark().line + 1;
  // exactly one trigger
  const char* triggers[] = {"at_s", "after_s", "on_phase", "trunk_above_deg", "trunk_below_deg"};
  int count = 0;
  for (const char* t : triggers) count += s.Has(t) ? 1 : 0;
  if (count != 1) {
    Fail(src, s.Mark(), s.Key("trigger"),
         "each step needs exactly one of at_s, after_s, on_phase, trunk_above_deg, "
         "trunk_below_deg (found " +
             std::to_string(count) + ")");
  }
  if (s.Has("at_s")) {
    step.trigger = PatientTrigger::kAtTime;
    step.time_s = s.Number("at_s", 0.0, 0.0, 3600.0, "s");
  } else if (s.Has("after_s")) {
    step.trigger = PatientTrigger::kAfterPrevious;
    step.time_s = s.Number("after_s", 0.0, 0.0, 3600.0, "s");
  } else if (s.Has("on_phase")) {
    step.trigger = PatientTrigger::kOnPhase;
    step.phase = static_cast<int>(s.Unsigned("on_phase", 0, 0, 15));
  } else if (s.Has("trunk_above_deg")) {
    step.trigger = PatientTrigger::kTrunkAbove;
    step.trigger_angle_rad = s.Number("trunk_above_deg", 0.0, -45.0, 90.0, "deg") * kRadPerDeg;
  } else {
    step.trigger = PatientTrigger::kTrunkBelow;
    step.trigger_angle_rad = s.Number("trunk_below_deg", 0.0, -45.0, 90.0, "deg") * kRadPerDeg;
  }
  // the action and only its own parameters
  const std::string action = s.Choice("action", "",
                                      {"lean_forward", "reach_forward", "hold", "follow", "unload",
                                       "pull_forward", "push_cop_back", "relax", "hold_bars",
                                       "release_bars"});
  step.action = ActionFromName(action);
  auto required = [&](const char* key) {
    if (!s.Has(key)) Fail(src, s.Mark(), s.Key(key), "missing (required by action " + action + ")");
  };
  switch (step.action) {
    case PatientAction::kLeanForward:
    case PatientAction::kReachForward:
      required("angle_deg");
      step.angle_rad = s.Number("angle_deg", 0.0, -30.0, 70.0, "deg") * kRadPerDeg;
      step.duration_s = s.Number("duration_s", 1.0, 0.0, 30.0, "s");
      break;
    case PatientAction::kUnload:
      required("fraction");
      step.fraction = s.Number("fraction", 0.0, 0.0, 1.0, "");
      step.duration_s = s.Number("duration_s", 0.5, 0.0, 30.0, "s");
      break;
    case PatientAction::kPullForward:
    case PatientAction::kPushCopBack:
      required("force_N");
      step.force_N = s.Number("force_N", 0.0, 0.0, 1200.0, "N");
      step.duration_s = s.Number("duration_s", 0.3, 0.0, 30.0, "s");
      break;
    case PatientAction::kRelax:
      step.duration_s = s.Number("duration_s", 0.5, 0.0, 30.0, "s");
      break;
    case PatientAction::kHold:
    case PatientAction::kFollow:
    case PatientAction::kHoldBars:
    case PatientAction::kReleaseBars:
      break;
  }
  s.Done();
  return step;
}

}  // namespace

void ParsePatient(const Source& src, StrictMap m, PatientParams* p) {
  p->reaction_time_s = m.Number("reaction_time_s", p->reaction_time_s, 0.0, 1.0, "s");
  p->feedback_delay_s = m.Number("feedback_delay_s", p->feedback_delay_s, 0.0, 0.5, "s");
  {
    StrictMap a = m.Sub("arms");
    p->max_vertical_per_arm_N =
        a.Number("max_vertical_per_arm_N", p->max_vertical_per_arm_N, 0.0, 1000.0, "N");
    p->max_horizontal_per_arm_N =
        a.Number("max_horizontal_per_arm_N", p->max_horizontal_per_arm_N, 0.0, 600.0, "N");
    p->max_moment_Nm = a.Number("max_moment_Nm", p->max_moment_Nm, 0.0, 300.0, "N m");
    p->muscle_time_constant_s =
        a.Number("muscle_time_constant_s", p->muscle_time_constant_s, 0.0, 1.0, "s");
    p->bar_height_m = a.Number("bar_height_m", p->bar_height_m, 0.6, 1.3, "m");
    p->shoulder_in_root_m.z() =
        a.Number("shoulder_height_m", p->shoulder_in_root_m.z(), 0.2, 0.8, "m above the pelvis");
    p->grip_stiffness_N_per_m =
        a.Number("grip_stiffness_N_per_m", p->grip_stiffness_N_per_m, 0.0, 10000.0, "N/m");
    p->grip_damping_Ns_per_m =
        a.Number("grip_damping_Ns_per_m", p->grip_damping_Ns_per_m, 0.0, 2000.0, "N s/m");
    p->grip_brace_back_only = a.Bool("grip_brace_back_only", p->grip_brace_back_only);
    p->grip_follow_time_constant_s = a.Number(
        "grip_follow_time_constant_s", p->grip_follow_time_constant_s, 0.0, 60.0, "s");
    a.Done();
  }
  {
    StrictMap t = m.Sub("trunk");
    p->trunk_kp_Nm_per_rad =
        t.Number("kp_Nm_per_rad", p->trunk_kp_Nm_per_rad, 0.0, 3000.0, "N m/rad");
    p->trunk_kd_Nms_per_rad =
        t.Number("kd_Nms_per_rad", p->trunk_kd_Nms_per_rad, 0.0, 500.0, "N m s/rad");
    p->trunk_gravity_comp = t.Number("gravity_comp", p->trunk_gravity_comp, 0.0, 1.5, "");
    p->follow_kd_Nms_per_rad =
        t.Number("follow_kd_Nms_per_rad", p->follow_kd_Nms_per_rad, 0.0, 500.0, "N m s/rad");
    t.Done();
  }
  const YAML::Node list = m.List("script");
  if (list) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      p->script.push_back(
          ParseStep(src, StrictMap(src, list[i], m.Key("script") + "[" + std::to_string(i) + "]",
                                   list[i].Mark())));
    }
  }
  m.Done();
}

}  // namespace halemu::emu::scenario_yaml
