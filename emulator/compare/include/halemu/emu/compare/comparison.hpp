// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "halemu/emu/perturbation.hpp"

/// The arithmetic of `halemu compare` (docs/engines.md): what two engines' runs of one
/// scenario are read back as (trace.csv and summary.json, docs/outputs.md), the tolerances,
/// and the comparison itself: per signal RMS / max difference on the scenario clock, per
/// event time differences and distributions over perturbed runs, each engine's dt vs dt/2
/// convergence error as the floor, verdict agreement, an overall result. Pure functions of
/// their inputs (no processes, no clock); the runner (runner.hpp) feeds them.
namespace halemu::emu::compare {

/// Bad input (a file, a key, a value): the message names the file, line, key and what is
/// allowed ("worlds/compare/tolerances.yaml:4:9: signals.joint_angle_deg.rms: -1 out of
/// range [0, 90] deg").
class CompareError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- a run read back ----

/// trace.csv: one row per control period, columns by name; an empty field is NaN.
struct Trace {
  std::string path;
  std::vector<std::string> columns;       ///< header order, "t" first
  std::vector<int64_t> t_us;              ///< each row's t, rounded to us (the alignment key)
  std::vector<std::vector<double>> data;  ///< data[column][row], SI as written
  /// The column named `name`, or nullptr.
  const std::vector<double>* Column(const std::string& name) const;
};

/// Parses a trace (header line with a "t" column, then numeric rows with t increasing).
/// Throws CompareError naming source_name, line and column on anything else.
Trace ParseTrace(std::istream& in, const std::string& source_name);
/// Reads trace.csv at path (CompareError if it cannot be opened or parsed).
Trace ReadTrace(const std::string& path);

/// One verdict of a run.
struct RunVerdict {
  std::string name;
  bool pass = false;
  double value = kNaN;  ///< null in the file: NaN
};

/// One event of a run, named for matching across runs: the summary's event `kind`
/// ("seat_off", "standing", ...) or "phase_<P>" for an entry into firmware phase P shown by
/// its telemetry (the first entry of `phases`, the first telemetry shown, is not a
/// transition and is left out); the n-th occurrence of a name (n >= 2) is "<name>#<n>".
struct RunEvent {
  std::string name;
  double t_s = 0.0;
};

/// The parts of summary.json a comparison uses.
struct RunSummary {
  std::string path;
  std::string backend;
  uint64_t seed = 0;
  double duration_s = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool interrupted = false;
  bool pass = false;
  std::vector<RunVerdict> verdicts;
  std::vector<RunEvent> events;  ///< phase entries and oracle / run events, in time order
  std::vector<std::string> failures;
  std::string command_line;
  /// The firmware died or went silent mid-run (firmware.died_during_run, or
  /// commands.unanswered_periods > 0): in lockstep a host that stalled a process past the
  /// firmware's wall-clock SYNC timeout or watchdog, or a firmware crash.
  bool firmware_lost = false;
  /// Reached the scenario's duration (not cut short by a dead firmware or an interruption).
  bool Complete() const { return !interrupted && sim_time_s >= duration_s - 1e-6; }
};

/// Parses summary.json text (CompareError naming source_name and the key on a missing or
/// mistyped field).
RunSummary ParseSummary(const std::string& json_text, const std::string& source_name);
/// Reads summary.json at path.
RunSummary ReadSummary(const std::string& path);
/// Names events for matching (RunEvent): phase entries after the first, then `events`.
std::vector<RunEvent> NameEvents(const std::vector<std::pair<int, double>>& phases,
                                 const std::vector<RunEvent>& kinds);

// ---- tolerances ----

/// A bound on the RMS and on the max (absolute) difference of one quantity over time, SI.
struct Tolerance {
  double rms = 0.0;
  double max = 0.0;
};

/// A quantity: a class of signals sharing a tolerance.
struct QuantitySpec {
  std::string name;      ///< "joint_angle"
  std::string file_key;  ///< key in tolerance files: "joint_angle_deg"
  std::string unit;      ///< SI unit of the trace and comparison.json: "rad"
  double file_scale;     ///< SI value = file value * file_scale
  double file_max;       ///< largest value a file may give, file units
};

/// Every quantity compared, in report order: joint_angle, torque, cop, pad_force,
/// seat_force, trunk_angle, com.
const std::vector<QuantitySpec>& Quantities();

/// Tolerances per quantity plus the rules of the comparison (docs/engines.md).
struct Tolerances {
  std::map<std::string, Tolerance> signals;  ///< quantity name -> SI bounds
  double event_time_s = 0.1;                 ///< bound on event time differences
  /// A difference within floor_factor x (sum of both engines' dt vs dt/2 errors) is below
  /// what either engine resolves (Richardson: each engine's error ~ 2 |x(h) - x(h/2)|).
  double floor_factor = 2.0;
  /// Event means may also differ by this many standard errors of their difference.
  double spread_sigmas = 2.0;
  /// Where each value was last set ("worlds/compare/tolerances.yaml:5"), for the report.
  std::map<std::string, std::string> origin;
  std::vector<std::string> sources;  ///< the files read, in order
};

/// Applies a tolerance document (YAML text of `source_name`) on top of *tol. With
/// `require_complete` every key must be present (the default file). Unknown keys, wrong
/// types, negative or too large values: CompareError (file, line, key, range).
/// Format: floor_factor, spread_sigmas, events: {time_s}, signals: {<quantity file_key>:
/// {rms, max}} (docs/engines.md).
void ApplyTolerances(const std::string& yaml_text, const std::string& source_name,
                     bool require_complete, Tolerances* tol);
/// The `compare: {tolerances: {...}}` section of a scenario file, if any, applied on top.
void ApplyScenarioTolerances(const std::string& scenario_path, Tolerances* tol);
/// Reads a tolerance file (CompareError if it cannot be opened).
void ApplyTolerancesFile(const std::string& path, bool require_complete, Tolerances* tol);

// ---- the comparison ----

/// A compared signal: a trace column and its quantity.
struct SignalSpec {
  std::string column;
  std::string quantity;
};
/// Every compared column: theta_<joint>_<side>_true, tau_<joint>_<side>_applied and _cmd,
/// x_cop_true, frf_<pad>_<side>_true, seat_force, trunk_angle, com_x, com_z.
const std::vector<SignalSpec>& ComparedSignals();

/// The difference a - b of one column over the rows both traces have (same t).
struct Difference {
  double rms = kNaN;               ///< over samples where both are finite
  double max = kNaN;               ///< largest |a - b|
  double t_max_s = kNaN;           ///< when
  std::size_t samples = 0;         ///< rows with both values finite
  std::size_t defined_in_one = 0;  ///< rows where exactly one is finite (e.g. COP, feet unloaded)
  double t_begin_s = kNaN;         ///< first common row
  double t_end_s = kNaN;           ///< last common row
  std::size_t common_rows = 0;     ///< rows with the same t in both
};

/// a - b on the scenario clock: rows are matched by t (us); rows only one trace has (one run
/// ended early) are left out. A column missing from either trace: CompareError.
Difference CompareColumn(const Trace& a, const Trace& b, const std::string& column);

/// The first time on the common clock at which |a - b| of `column` exceeds threshold (NaN:
/// never): where two runs start to part. A missing column: CompareError.
double FirstExceedance(const Trace& a, const Trace& b, const std::string& column, double threshold);

/// Event times of one engine over its repetitions.
struct Distribution {
  std::size_t runs = 0;     ///< repetitions looked at
  std::size_t present = 0;  ///< of which had the event
  double mean = kNaN, std = kNaN, min = kNaN, max = kNaN, median = kNaN;  ///< s; std: n - 1
  std::vector<double> times;  ///< per repetition (NaN: absent), repetition order
};
/// Statistics of times (NaN = absent in that repetition).
Distribution Distribute(const std::vector<double>& times);

/// Whether something happens in all, some or none of an engine's repetitions.
enum class Presence { kNone, kSome, kAll };
Presence PresenceOf(std::size_t count, std::size_t total);
const char* PresenceName(Presence p);

/// One run as the comparison sees it.
struct RunRecord {
  std::string id;  ///< "bullet-0", "ode-3", "bullet-half"
  std::string backend;
  std::string dir;         ///< relative to the comparison folder: "runs/bullet-0"
  uint64_t perturb = 0;    ///< repetition K (0: nominal)
  bool half_step = false;  ///< run at half the scenario's physics step
  uint64_t physics_step_us = 0;
  Perturbation perturbation;
  int exit_code = -1;  ///< of `halemu run` (-1: not run or killed)
  int attempts = 0;    ///< times it was started (retries after a lost firmware)
  std::vector<std::string> retried_because;  ///< why each earlier attempt was not kept
  std::string error;                         ///< why its results could not be read ("" = read)
  bool loaded = false;                       ///< summary and trace read
  RunSummary summary;
  Trace trace;
};

/// One engine's runs: reps[0] nominal, reps[k] perturbation k; half = nominal at h/2.
struct EngineRuns {
  std::string backend;
  std::vector<RunRecord> reps;
  RunRecord half;
};

/// The comparison of one signal.
struct SignalResult {
  SignalSpec spec;
  std::string unit;
  Difference nominal;                       ///< engine 0 - engine 1, nominal runs
  double t_first_above_tolerance_s = kNaN;  ///< first |difference| > tolerance.max (NaN: never)
  std::array<Difference, 2> convergence;    ///< each engine: h vs h/2 (nominal)
  std::array<double, 2> spread_rms{kNaN, kNaN};  ///< each engine: max RMS of rep k vs nominal
  std::vector<Difference> pairs;                 ///< engine 0 rep k - engine 1 rep k, k = 1..
  Tolerance tolerance;                           ///< stated
  Tolerance floor;                               ///< floor_factor x (conv 0 + conv 1)
  Tolerance limit;                               ///< max(tolerance, floor), per bound
  /// Median over the nominal and the perturbed pairs, RMS and max each on its own (with 3 or
  /// more pairs; NaN otherwise): one pair's difference is one draw from the scenario's
  /// chaotic spread, the median is the typical one (docs/engines.md, "What is compared").
  Tolerance pair_median{kNaN, kNaN};
  bool consistent = false;
  std::string within;  ///< "tolerance", "floor" (above the tolerance, below the floor),
                       ///< "spread" (the nominal pair above the limit, the median pair
                       ///< within it), "exceeds", or "no data"
};

/// The comparison of one event.
struct EventResult {
  std::string name;
  std::array<double, 2> nominal_t_s{kNaN, kNaN};    ///< NaN: absent
  double nominal_difference_s = kNaN;               ///< engine 0 - engine 1
  std::array<Distribution, 2> distribution;         ///< over each engine's repetitions
  std::array<double, 2> convergence_s{kNaN, kNaN};  ///< |t(h) - t(h/2)|, NaN: absent in one
  std::array<Presence, 2> presence{Presence::kNone, Presence::kNone};
  double mean_difference_s = kNaN;  ///< mean 0 - mean 1
  double standard_error_s = kNaN;   ///< sqrt(s0^2/n0 + s1^2/n1)
  double tolerance_s = 0.0;
  double floor_s = 0.0;  ///< floor_factor x (conv 0 + conv 1) (0 where unknown)
  double limit_s = 0.0;  ///< max(tolerance, floor) + spread_sigmas x standard error
  bool consistent = false;
  std::string note;
};

/// Pass / fail of one verdict (or "pass", the run's overall result) on both engines.
struct VerdictResult {
  std::string name;
  std::array<std::optional<bool>, 2> nominal;  ///< nullopt: not in that run
  std::array<std::optional<bool>, 2> half_step;
  std::array<std::size_t, 2> passes{};  ///< over the repetitions at h
  std::array<std::size_t, 2> runs{};
  bool agree = false;  ///< same nominal outcome and same all / some / none over repetitions
};

/// Everything the comparison found.
struct Comparison {
  std::vector<SignalResult> signals;
  std::vector<EventResult> events;
  std::vector<VerdictResult> verdicts;
  bool complete = false;             ///< every run produced its results
  bool consistent = false;           ///< complete, and every signal, event and verdict agrees
  std::vector<std::string> reasons;  ///< why not consistent (empty when consistent)
};

/// Compares two engines' runs under `tol`. Never throws on run contents: a run that could
/// not be read makes the comparison incomplete (CompareError only for a tolerance missing
/// for a compared quantity).
Comparison Compare(const EngineRuns& a, const EngineRuns& b, const Tolerances& tol);

/// "consistent", "inconsistent" or "incomplete".
const char* ResultName(const Comparison& c);

}  // namespace halemu::emu::compare
