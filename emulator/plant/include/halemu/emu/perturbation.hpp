// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include "halemu/emu/scenario.hpp"

/// Small seeded perturbations of a scenario for repeated runs (`halemu run --perturb K`,
/// `halemu compare`): contact sequences are chaotic, so an engine is judged by the spread of
/// its results over slightly different starts, not by one trajectory (docs/engines.md).
/// Repetition K of seed S is the same perturbation whatever the engine, the step or the bus;
/// K = 0 is the scenario unchanged.
namespace halemu::emu {

/// Largest perturbation of each kind; each is drawn uniformly in [-max, +max].
struct PerturbationParams {
  double knee_max_rad = 1.5 * 3.14159265358979323846 / 180.0;   ///< seated start knee angle
  double trunk_max_rad = 1.0 * 3.14159265358979323846 / 180.0;  ///< seated start trunk pitch
  double step_time_max_s = 0.030;  ///< each planned script step (at_s, after_s > 0)
  double reaction_max_s = 0.020;   ///< the patient's reaction time
};

/// What one repetition changed (all zero for index 0).
struct Perturbation {
  uint64_t index = 0;             ///< repetition K
  double knee_delta_rad = 0.0;    ///< added to start.knee_rad (seated starts only)
  double trunk_delta_rad = 0.0;   ///< added to start.trunk_rad (seated starts only)
  double reaction_delta_s = 0.0;  ///< added to patient.reaction_time_s
  /// Added to each script step's time_s, in script order (0 for steps not perturbed:
  /// triggers on phase / trunk angle, and after_s: 0, which means "with the previous one").
  std::vector<double> step_delta_s;
};

/// Stable stream id of the perturbations (NoiseSource(DeviceSeed(seed, kPerturbationStream),
/// index)): independent of every device's noise.
inline constexpr uint64_t kPerturbationStream = 41;

/// Perturbs `scenario` in place for repetition `index` of run seed `seed` (index 0: no
/// change) and returns what was changed. Results stay inside the scenario format's ranges
/// (start.knee_deg 60..110, start.trunk_deg -20..45, times >= 0). A standing start keeps
/// its posture (the plant builds it from no parameter): only the timing changes.
Perturbation PerturbScenario(Scenario* scenario, uint64_t seed, uint64_t index,
                             const PerturbationParams& params = PerturbationParams{});

}  // namespace halemu::emu
