// SPDX-License-Identifier: MIT
#pragma once
// One sit -> stand -> sit cycle of the firmware core against the controller tests' synthetic
// wearer (tests/firmware/core/rig.hpp), recorded as the core's inputs period by period, so a
// benchmark or an instruction count can replay exactly the same calls of fw::Step.
#include <array>
#include <vector>

#include "../firmware/core/rig.hpp"
#include "halemu/fw/controller.hpp"

namespace halemu::fw::test {

/// The recorded cycle and how many periods it spent in each phase (index = Phase value).
struct RecordedCycle {
  std::vector<Inputs> inputs;
  std::array<int, 5> periods_in_phase{};
};

/// Seated until armed, leans, rises following the references, stands 3 s, shifts the COP
/// to the heels to ask for the descent, is lowered following the references, sits 1 s.
inline RecordedCycle RecordCycle(const Params& params = DefaultParams()) {
  RecordedCycle c;
  Rig rig(params);
  auto step = [&](bool follow, double cop_m = -1.0) {
    if (follow) rig.FollowReferences();
    if (cop_m > -0.5) {
      for (double& cop : rig.scene().foot_cop_m) cop = cop_m;
    }
    rig.Step([&](Inputs& in) { c.inputs.push_back(in); });
    ++c.periods_in_phase[static_cast<int>(rig.phase())];
  };
  // seated, then leaning until the rise starts
  rig.scene() = SeatedScene(params.total_mass_kg);
  for (int i = 0; i < 1500; ++i) step(false);
  rig.scene() = LeanScene(params.total_mass_kg);
  for (int i = 0; i < 5000 && rig.phase() == Phase::kSitting; ++i) step(false);
  // the rise, then standing
  for (int i = 0; i < 20000 && rig.phase() == Phase::kSitToStand; ++i) step(true);
  for (int i = 0; i < 3000; ++i) step(true);
  // the COP back to the heels until the descent starts, then lowered onto the chair
  for (int i = 0; i < 5000 && rig.phase() == Phase::kStanding; ++i) step(true, kHeelX + 0.01);
  for (int i = 0; i < 20000 && (rig.phase() == Phase::kStandToSit || rig.phase() == Phase::kSeating);
       ++i) {
    step(true);
  }
  for (int i = 0; i < 1000; ++i) step(false);
  return c;
}

}  // namespace halemu::fw::test
