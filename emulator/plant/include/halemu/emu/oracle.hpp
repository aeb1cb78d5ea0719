// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "halemu/emu/plant.hpp"
#include "halemu/emu/reaction_check.hpp"
#include "halemu/emu/scenario.hpp"
#include "halemu/emu/support_polygon.hpp"

/// The oracle: judges a run from ground truth only (never from what the firmware believes),
/// with the thresholds of the scenario's `oracle` section and its `pass` criteria.
namespace halemu::emu {

/// One thing that happened (the first period a condition held), for the run summary.
struct OracleEvent {
  double t_s = 0.0;
  std::string kind;    ///< fall_fast_descent, fall_descent_without_sit, hoist_loaded,
                       ///< fall_hard_landing, joint_past_stop, other_contact,
                       ///< com_unsupported, com_onto_seat (a spell off the feet the seat
                       ///< caught), landing, transfer_started, seat_off, standing, seated,
                       ///< reaction_not_performed; the 3-D body also fall_to_side
  std::string detail;  ///< e.g. "knee_l 138.2 deg", "shank_l"
};

/// One pass criterion's result.
struct Verdict {
  std::string name;  ///< the pass key, e.g. "standing_reached_by_s"
  bool pass = false;
  double value = 0.0;  ///< what was observed (NaN: never observed)
  double limit = 0.0;  ///< the criterion
  std::string unit;
};

/// Running figures of a run.
struct OracleSummary {
  double first_standing_s = std::numeric_limits<double>::quiet_NaN();
  double transfer_started_s = std::numeric_limits<double>::quiet_NaN();
  int falls = 0;  ///< fall events (each counted once per onset; hard landings included)
  double max_hoist_N = 0.0;
  double max_stop_excursion_rad = 0.0;  ///< worst angle beyond an anatomical stop
  int other_contact_periods = 0;
  double com_unsupported_s = 0.0;  ///< time beyond the debounce, seat catches excluded
  /// Time off the feet (beyond the debounce) in spells the seat caught: they ended in a
  /// landing within fast_descent_mps, the pelvis at most 3 cm below where they began.
  double seat_caught_s = 0.0;
  int seat_catches = 0;  ///< such spells
  int landings = 0;      ///< the seat taking him (not seated -> seated), the start excluded
  int hard_landings = 0;  ///< landings faster than fast_descent_mps (counted in falls too)
  double max_landing_speed_mps = 0.0;  ///< fastest pelvis descent at a seat contact, m/s (>= 0)
  /// Largest peak seat force within 0.3 s of a seat contact, N.
  double max_landing_seat_force_N = 0.0;
  double min_cop_pct_standing = std::numeric_limits<double>::quiet_NaN();
  double max_cop_pct_standing = std::numeric_limits<double>::quiet_NaN();
  double max_seat_force_N = 0.0;
  /// Time the stated reaction was not what the suit and body did, beyond the debounce, s
  /// (reaction_performed; ReactionCheck).
  double reaction_mismatch_s = 0.0;
  bool seated = false;         ///< at the last observation
  bool seated_flexed = false;  ///< seated with both knees beyond seated_knee (last observation)
  bool standing = false;       ///< at the last observation
  double last_t_s = 0.0;
};

/// The 3-D body's support polygon in the floor plane (x, y world): the convex hull of the
/// pads of each foot that carries more than 10 N (the A-P support's rule), counter-clockwise.
/// Empty when no foot carries.
std::vector<Eigen::Vector2d> FeetSupportPolygon(const PlantTruth& truth);

/// How far the CoM's ground projection lies outside the 3-D body's support (m, > 0 outside;
/// FeetSupportPolygon, DistanceOutside). The seat and the bars count as support by the
/// oracle's own rules (seated; bars above bar_support_N), not as polygon points.
double ComOutsideFeet(const PlantTruth& truth);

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
  /// A sit is commanded in phases 3 and 4, and while `lowering`: the firmware shows a
  /// protective stop that lowers him onto the seat (its reaction LOWER).
  void Observe(const PlantTruth& truth, int phase, bool lowering = false);
  /// The same, with the reaction the firmware states (DBC VAL_ REACTION, -1: unknown), which
  /// the verdict reaction_performed compares with what the units and the body do.
  void Observe(const PlantTruth& truth, int phase, bool lowering, int reaction);
  /// True when the truth shows him seated / standing (thresholds of the scenario).
  bool Seated(const PlantTruth& truth) const;
  bool Standing(const PlantTruth& truth) const;
  const OracleSummary& Summary() const { return summary_; }
  const std::vector<OracleEvent>& Events() const { return events_; }
  /// One verdict per pass criterion present in the scenario, in the order of docs/scenarios.md.
  std::vector<Verdict> Verdicts() const;

 private:
  /// Records an event unless 200 of its kind are already kept; true when kept.
  bool Event(double t_s, const char* kind, std::string detail);
  bool Persist(bool condition, double dt_s, double min_s, double* timer) const;

  OracleSpec spec_;
  PassCriteria pass_;
  std::array<double, 3> lower_rad_{}, upper_rad_{};
  bool started_seated_ = true;
  OracleSummary summary_;
  std::vector<OracleEvent> events_;
  ReactionCheck reaction_check_;
  bool judge_reaction_ = false;  // reaction_performed is one of the verdicts
  bool reported_reaction_ = false;
  std::map<std::string, int> event_counts_;  // events reported per kind (kept or not)
  // edge and debounce state
  double last_t_s_ = 0.0;
  bool first_ = true;
  double fast_descent_timer_ = 0.0, slow_descent_timer_ = 0.0, unsupported_timer_ = 0.0,
         seat_off_timer_ = 0.0, side_fall_timer_ = 0.0;
  bool in_fall_ = false, in_hoist_ = false, in_stop_ = false, in_other_ = false,
       in_unsupported_ = false;
  bool was_seated_ = false;   // last period's Seated()
  double prev_vz_mps_ = 0.0;  // last period's pelvis vertical speed
  // the current spell off the support: pelvis height where it began (NaN: none), its time
  // counted so far, com_unsupported_s before it, the index of its event (-1: none kept)
  double spell_start_z_m_ = std::numeric_limits<double>::quiet_NaN();
  double spell_counted_s_ = 0.0, unsupported_before_spell_s_ = 0.0;
  int spell_event_ = -1;
  // the current landing: time left in its window (< 0: none), speed, peak force, its time
  double landing_left_s_ = -1.0;
  double landing_speed_mps_ = 0.0, landing_peak_N_ = 0.0, landing_t_s_ = 0.0;
};

}  // namespace halemu::emu
