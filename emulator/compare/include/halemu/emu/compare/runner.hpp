// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "halemu/emu/compare/comparison.hpp"
#include "halemu/emu/perturbation.hpp"

/// `halemu compare SCENARIO` (docs/engines.md): runs the scenario on two engines as real
/// `halemu run` child processes (each its own folder and userspace bus, the same firmware and
/// seed), N perturbed repetitions each plus a run at half the physics step, up to J at once;
/// reads their trace.csv and summary.json back and writes comparison.json and comparison.md.
namespace halemu::emu::compare {

/// Exit codes of `halemu compare`.
inline constexpr int kExitConsistent = 0;    ///< every signal, event and verdict agrees
inline constexpr int kExitInconsistent = 1;  ///< a difference above its limit, a verdict
                                             ///< disagreement, a run cut short, interrupted
inline constexpr int kExitBadInput = 2;      ///< bad option, scenario or tolerance file, or
                                             ///< a run that could not be made (its exit 2)

/// Everything `halemu compare` takes.
struct CompareOptions {
  std::string scenario_path;
  /// Two distinct engines, or three: then every pair is compared and the third engine
  /// referees a disagreement of two (referee.hpp).
  std::vector<std::string> backends{"bullet", "ode"};
  uint64_t runs = 4;      ///< perturbed repetitions per engine (besides the nominal run)
  bool has_seed = false;  ///< seed given: replaces the scenario's
  uint64_t seed = 0;
  std::string out_dir;  ///< "" = runs/compare-<scenario name>
  unsigned jobs = 0;    ///< runs at once, 0 = the number of CPUs
  /// Restarts of a run whose firmware was lost mid-run (or that could not start): lockstep
  /// runs are deterministic, so a retry reproduces the run a stalled host cut short and
  /// cannot hide a real result (a firmware that dies by itself dies again).
  unsigned retries = 3;
  std::string tolerances_path;          ///< applied last, over the default file and the scenario's
  std::string default_tolerances_path;  ///< "" = next to the scenario, else the source tree's
  std::string firmware_path;            ///< passed to every run ("" = halemu run's lookup)
  /// More arguments for every `halemu run` (e.g. --latency-us=300); the ones compare sets
  /// itself (--backend, --seed, --out, --bus, --firmware, --perturb, --physics-step-us,
  /// --mode) are refused.
  std::vector<std::string> run_args;
  std::string self_path;  ///< the halemu executable the runs are started with
  bool progress = true;   ///< a line per finished run on stderr
  /// If set: receives the absolute output folder once it is known (`--json`).
  std::string* out_dir_result = nullptr;
};

/// What a comparison was run with (the header of comparison.json).
struct CompareSetup {
  std::string scenario_name;
  std::string scenario_file;  ///< absolute
  uint64_t seed = 0;
  std::array<std::string, 2> backends;
  uint64_t runs = 0;  ///< perturbed repetitions per engine
  uint64_t control_period_us = 0;
  uint64_t physics_step_us = 0;  ///< the scenario's h
  uint64_t half_step_us = 0;     ///< h/2
  double duration_s = 0.0;
  unsigned jobs = 0;
  unsigned retries = 0;
  PerturbationParams perturbation;
  std::string command_line;  ///< replays the comparison
  double wall_time_s = 0.0;  ///< the whole comparison
};

/// Runs a comparison; returns the exit code. Messages on stderr, the result on stdout.
int RunCompare(const CompareOptions& options);

/// comparison.json (docs/engines.md lists every key).
std::string ComparisonJson(const CompareSetup& setup, const EngineRuns& a, const EngineRuns& b,
                           const Tolerances& tol, const Comparison& c, int exit_code);
/// comparison.md: the same, for people.
std::string ComparisonMarkdown(const CompareSetup& setup, const EngineRuns& a, const EngineRuns& b,
                               const Tolerances& tol, const Comparison& c);

/// The default tolerance file for a scenario: compare/tolerances.yaml in the scenario's
/// folder if it exists, else fallback (the source tree's worlds/compare/tolerances.yaml).
std::string DefaultTolerancesPath(const std::string& scenario_path, const std::string& fallback);

}  // namespace halemu::emu::compare
