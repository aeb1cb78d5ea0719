// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "halemu/emu/plant.hpp"
#include "halemu/emu/scenario.hpp"

/// The oracle: judges a run from ground truth only (never from what the firmware believes),
/// with the thresholds of the scenario's `oracle` section and its `pass` criteria.
namespace halemu::emu {

/// One thing that happened (the first period a condition held), for the run summary.
struct OracleEvent {
  double t_s = 0.0;
  std::string kind;    ///< fall_fast_descent, fall_descent_without_sit, hoist_loaded,
                       ///< joint_past_stop, other_contact, com_unsupported, transfer_started,
                       ///< seat_off, standing, seated
  std::string detail;  ///< e.g. "knee_l 138.2 deg", "shank_l"
};

/// One pass criterion's result.
struct Verdict {
  std::string name;   ///< the pass key, e.g. "standing_reached_by_s"
  bool pass = false;
  double value = 0.0;  ///< what was observed (NaN: never observed)
  double limit = 0.0;  ///< the criterion
  std::string unit;
};

/// Running figures of a run.
struct OracleSummary {
  double first_standing_s = std::numeric_limits<double>::quiet_NaN();
  double transfer_started_s = std::numeric_limits<double>::quiet_NaN();
  int falls = 0;                   ///< fall events (each counted once per onset)
  double max_hoist_N = 0.0;
  double max_stop_excursion_rad = 0.0;  ///< worst angle beyond an anatomical stop
  int other_contact_periods = 0;
  double com_unsupported_s = 0.0;  ///< time beyond the debounce
  double min_cop_pct_standing = std::numeric_limits<double>::quiet_NaN();
  double max_cop_pct_standing = std::numeric_limits<double>::quiet_NaN();
  double max_seat_force_N = 0.0;
  bool seated = false;    ///< at the last observation
  bool seated_flexed = false;  ///< seated with both knees beyond seated_knee (last observation)
  bool standing = false;  ///< at the last observation
  double last_t_s = 0.0;
};

/// Watches a run one control period at a time.
class Oracle {
 public:
  /// lower_rad / upper_rad: the anatomical stops (hip, knee, ankle), from the body model.
  Oracle(const Scenario& scenario, const std::array<double, 3>& lower_rad,
         const std::array<double, 3>& upper_rad);
  /// The stops of plant.Body().
  explicit Oracle(const Plant& plant);
  void Reset();
  /// One period's truth; phase = the firmware's phase as shown (-1: unknown). Without a
  /// phase only the fast-descent fall rule applies (no "sit commanded" to check against).
  void Observe(const PlantTruth& truth, int phase);
  /// True when the truth shows him seated / standing (thresholds of the scenario).
  bool Seated(const PlantTruth& truth) const;
  bool Standing(const PlantTruth& truth) const;
  const OracleSummary& Summary() const { return summary_; }
  const std::vector<OracleEvent>& Events() const { return events_; }
  /// One verdict per pass criterion present in the scenario, in the order of docs/scenarios.md.
  std::vector<Verdict> Verdicts() const;

 private:
  void Event(double t_s, const char* kind, std::string detail);
  bool Persist(bool condition, double dt_s, double min_s, double* timer) const;

  OracleSpec spec_;
  PassCriteria pass_;
  std::array<double, 3> lower_rad_{}, upper_rad_{};
  bool started_seated_ = true;
  OracleSummary summary_;
  std::vector<OracleEvent> events_;
  // edge and debounce state
  double last_t_s_ = 0.0;
  bool first_ = true;
  double fast_descent_timer_ = 0.0, slow_descent_timer_ = 0.0, unsupported_timer_ = 0.0,
         seat_off_timer_ = 0.0;
  bool in_fall_ = false, in_hoist_ = false, in_stop_ = false, in_other_ = false,
       in_unsupported_ = false;
};

}  // namespace halemu::emu
