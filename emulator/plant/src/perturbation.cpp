// SPDX-License-Identifier: MIT
#include "halemu/emu/perturbation.hpp"

#include <algorithm>
#include <cmath>

#include "halemu/emu/noise.hpp"

namespace halemu::emu {

namespace {
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
}  // namespace

Perturbation PerturbScenario(Scenario* scenario, uint64_t seed, uint64_t index,
                             const PerturbationParams& params) {
  Perturbation p;
  p.index = index;
  p.step_delta_s.assign(scenario->patient.script.size(), 0.0);
  if (index == 0) return p;

  // one stream per (seed, repetition); draws in a fixed order whatever the scenario uses
  NoiseSource noise(DeviceSeed(seed, kPerturbationStream), index);
  const double knee = noise.Uniform(-params.knee_max_rad, params.knee_max_rad);
  const double trunk = noise.Uniform(-params.trunk_max_rad, params.trunk_max_rad);
  const double reaction = noise.Uniform(-params.reaction_max_s, params.reaction_max_s);

  // initial posture (seated: the plant solves ankle and hip from these two)
  if (scenario->start.posture == StartSpec::Posture::kSeated) {
    const double knee_rad =
        std::clamp(scenario->start.knee_rad + knee, 60.0 * kRadPerDeg, 110.0 * kRadPerDeg);
    const double trunk_rad =
        std::clamp(scenario->start.trunk_rad + trunk, -20.0 * kRadPerDeg, 45.0 * kRadPerDeg);
    p.knee_delta_rad = knee_rad - scenario->start.knee_rad;
    p.trunk_delta_rad = trunk_rad - scenario->start.trunk_rad;
    scenario->start.knee_rad = knee_rad;
    scenario->start.trunk_rad = trunk_rad;
  }

  // the patient's reaction time to what he perceives
  const double reaction_s = std::max(0.0, scenario->patient.reaction_time_s + reaction);
  p.reaction_delta_s = reaction_s - scenario->patient.reaction_time_s;
  scenario->patient.reaction_time_s = reaction_s;

  // planned steps: each start time moves (one draw per step, used or not)
  for (std::size_t i = 0; i < scenario->patient.script.size(); ++i) {
    BehaviourStep& step = scenario->patient.script[i];
    const double d = noise.Uniform(-params.step_time_max_s, params.step_time_max_s);
    const bool timed = step.trigger == PatientTrigger::kAtTime ||
                       (step.trigger == PatientTrigger::kAfterPrevious && step.time_s > 0.0);
    if (!timed) continue;
    const double t_s = std::max(0.0, step.time_s + d);
    p.step_delta_s[i] = t_s - step.time_s;
    step.time_s = t_s;
  }
  return p;
}

}  // namespace halemu::emu
