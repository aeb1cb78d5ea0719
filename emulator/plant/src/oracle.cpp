// SPDX-License-Identifier: MIT
#include "halemu/emu/oracle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace halemu::emu {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegPerRad = 180.0 / M_PI;
/// Debounces (s): physics contact transients are not events.
constexpr double kDescentPersist_s = 0.02;
constexpr double kUnsupportedPersist_s = 0.05;
constexpr double kSeatOffPersist_s = 0.25;
/// The seat as a support (com_supported): a spell of the CoM off the feet, bars under
/// bar_support_N, that ends in the seat taking him with the pelvis at most this much lower
/// than where the spell began is the seat catching him, not a loss of support, provided the
/// landing is gentle (contact speed within fast_descent_mps, the no_fall landing check). 3 cm:
/// the height above the seat the firmware's descent leaves to the decay (controller.md
/// section 4, item 12), i.e. the last part of a descent, where the seat is the nearest
/// support; a spell that begins higher is a loss of balance whatever follows.
constexpr double kSeatCatchDrop_m = 0.03;
/// After a seat contact: the window in which its peak seat force is taken (the contact
/// transient of a landing is over within ~50 ms in the plant).
constexpr double kLandingWindow_s = 0.3;
/// Events kept per run and kind, as first reported (the counts in the summary keep
/// counting): one kind that recurs every cycle (a landing) must not crowd out a rare one
/// (a contact in cycle 700 of a soak).
constexpr int kMaxEventsPerKind = 200;

std::array<double, 3> Stops(const Plant& plant, bool upper) {
  std::array<double, 3> out{};
  for (const Link& link : plant.Body().links) {
    if (link.joint_index >= 0 && link.joint_index < 3) {
      out[link.joint_index] = upper ? link.upper_rad : link.lower_rad;
    }
  }
  return out;
}
}  // namespace

std::vector<Eigen::Vector2d> FeetSupportPolygon(const PlantTruth& truth) {
  std::vector<Eigen::Vector2d> points;
  for (int side = 0; side < 2; ++side) {
    if (!(truth.sole_load_N[side] > kLoadedFoot_N)) continue;
    for (int p = side * 3; p < side * 3 + 3; ++p) {
      points.emplace_back(truth.pad_x_m[p], truth.pad_y_m[p]);
    }
  }
  return ConvexHull(std::move(points));
}

double ComOutsideFeet(const PlantTruth& truth) {
  return DistanceOutside(FeetSupportPolygon(truth), truth.com_m.head<2>());
}

Oracle::Oracle(const Scenario& scenario, const std::array<double, 3>& lower_rad,
               const std::array<double, 3>& upper_rad)
    : spec_(scenario.oracle),
      pass_(scenario.pass),
      lower_rad_(lower_rad),
      upper_rad_(upper_rad),
      started_seated_(scenario.start.posture == StartSpec::Posture::kSeated),
      reaction_check_(scenario.oracle.seat_contact_N),
      // by default judged in fault runs, where a reaction is stated (docs/outputs.md)
      judge_reaction_(scenario.pass.reaction_performed.value_or(!scenario.faults.empty())) {}

Oracle::Oracle(const Plant& plant)
    : Oracle(plant.GetScenario(), Stops(plant, false), Stops(plant, true)) {}

void Oracle::Reset() {
  summary_ = OracleSummary{};
  events_.clear();
  event_counts_.clear();
  last_t_s_ = 0.0;
  first_ = true;
  fast_descent_timer_ = slow_descent_timer_ = unsupported_timer_ = seat_off_timer_ = 0.0;
  side_fall_timer_ = 0.0;
  in_fall_ = in_hoist_ = in_stop_ = in_other_ = in_unsupported_ = false;
  was_seated_ = false;
  prev_vz_mps_ = 0.0;
  spell_start_z_m_ = kNaN;
  spell_counted_s_ = unsupported_before_spell_s_ = 0.0;
  spell_event_ = -1;
  landing_left_s_ = -1.0;
  landing_speed_mps_ = landing_peak_N_ = 0.0;
  landing_t_s_ = 0.0;
  reaction_check_ = ReactionCheck(spec_.seat_contact_N);
  reported_reaction_ = false;
}

void Oracle::Observe(const PlantTruth& truth, int phase, bool lowering, int reaction) {
  Observe(truth, phase, lowering);
  reaction_check_.Observe(truth, reaction);
  summary_.reaction_mismatch_s = reaction_check_.MismatchS();
  if (!reported_reaction_ && !std::isnan(reaction_check_.FirstMismatchS())) {
    reported_reaction_ = true;
    Event(reaction_check_.FirstMismatchS(), "reaction_not_performed",
          reaction_check_.FirstMismatch());
  }
}

bool Oracle::Seated(const PlantTruth& truth) const {
  return truth.seat_force_N > spec_.seat_contact_N;
}

bool Oracle::Standing(const PlantTruth& truth) const {
  return !Seated(truth) && std::max(truth.q_rad[1], truth.q_rad[4]) < spec_.standing_knee_rad &&
         std::max(truth.q_rad[0], truth.q_rad[3]) < spec_.standing_hip_rad &&
         truth.sole_load_N[0] + truth.sole_load_N[1] > 0.0;
}

bool Oracle::Event(double t_s, const char* kind, std::string detail) {
  if (++event_counts_[kind] > kMaxEventsPerKind) return false;
  events_.push_back({t_s, kind, std::move(detail)});
  return true;
}

bool Oracle::Persist(bool condition, double dt_s, double min_s, double* timer) const {
  *timer = condition ? *timer + dt_s : 0.0;
  return condition && *timer >= min_s - 1e-12;
}

void Oracle::Observe(const PlantTruth& truth, int phase, bool lowering) {
  const double t = static_cast<double>(truth.t_us) * 1e-6;
  const double dt = first_ ? 0.0 : t - last_t_s_;
  if (first_) {
    // the initial posture is not an event, nor a landing
    summary_.seated = Seated(truth);
    was_seated_ = summary_.seated;
    prev_vz_mps_ = truth.pelvis_velocity_mps.z();
  }
  first_ = false;
  last_t_s_ = t;
  summary_.last_t_s = t;
  const bool seated = Seated(truth);
  const bool standing = Standing(truth);
  char buf[96];

  // posture milestones
  if (standing && std::isnan(summary_.first_standing_s)) {
    summary_.first_standing_s = t;
    Event(t, "standing", "");
  }
  if (seated && !summary_.seated) Event(t, "seated", "");
  summary_.seated = seated;
  summary_.seated_flexed =
      seated && std::min(truth.q_rad[1], truth.q_rad[4]) > spec_.seated_knee_rad;
  summary_.standing = standing;
  summary_.max_seat_force_N = std::max(summary_.max_seat_force_N, truth.seat_force_N);
  if (standing && !std::isnan(truth.cop_pct)) {
    summary_.min_cop_pct_standing = std::isnan(summary_.min_cop_pct_standing)
                                        ? truth.cop_pct
                                        : std::min(summary_.min_cop_pct_standing, truth.cop_pct);
    summary_.max_cop_pct_standing = std::isnan(summary_.max_cop_pct_standing)
                                        ? truth.cop_pct
                                        : std::max(summary_.max_cop_pct_standing, truth.cop_pct);
  }

  // transfer started: the firmware shows a transfer phase, or he left the seat
  const bool seat_off =
      Persist(started_seated_ && !seated, dt, kSeatOffPersist_s, &seat_off_timer_);
  if (std::isnan(summary_.transfer_started_s) && (seat_off || phase == 1 || phase == 3)) {
    summary_.transfer_started_s = t;
    Event(t, "transfer_started", seat_off ? "seat unloaded" : "phase " + std::to_string(phase));
  }

  // falls: fast pelvis descent; any descent while no sit is commanded (phase known): the
  // firmware sits him down (phases 3, 4) or a protective stop lowers him onto the seat
  const double vz = truth.pelvis_velocity_mps.z();
  const bool fast =
      Persist(vz < -spec_.fast_descent_mps, dt, kDescentPersist_s, &fast_descent_timer_);
  const bool sit_commanded = phase == 3 || phase == 4 || lowering;
  const bool slow =
      Persist(phase >= 0 && !sit_commanded && !seated && vz < -spec_.descent_without_sit_mps, dt,
              kDescentPersist_s, &slow_descent_timer_);
  // the 3-D body: rolling over to one side (the planar body has no roll)
  const bool side = truth.body_3d &&
                    Persist(std::abs(truth.pelvis_roll_rad) > spec_.side_fall_roll_rad, dt,
                            kDescentPersist_s, &side_fall_timer_);
  const bool falling = fast || slow || side;
  if (falling && !in_fall_) {
    ++summary_.falls;
    if (fast || slow) {
      std::snprintf(buf, sizeof buf, "pelvis %.2f m/s at %.3f m, phase %d", vz,
                    truth.pelvis_m.z(), phase);
    } else {
      std::snprintf(buf, sizeof buf, "pelvis roll %.1f deg (limit %.1f), com y %.3f m, phase %d",
                    truth.pelvis_roll_rad * kDegPerRad, spec_.side_fall_roll_rad * kDegPerRad,
                    truth.com_m.y(), phase);
    }
    Event(t, fast ? "fall_fast_descent" : slow ? "fall_descent_without_sit" : "fall_to_side", buf);
  }
  in_fall_ = falling;

  // the hoist took load
  summary_.max_hoist_N = std::max(summary_.max_hoist_N, truth.hoist_force_N);
  const bool hoist = truth.hoist_force_N > spec_.hoist_loaded_N;
  if (hoist && !in_hoist_) {
    std::snprintf(buf, sizeof buf, "%.0f N", truth.hoist_force_N);
    Event(t, "hoist_loaded", buf);
  }
  in_hoist_ = hoist;

  // anatomical stops
  double worst = 0.0;
  int worst_joint = -1;
  for (int i = 0; i < kNumJoints; ++i) {
    const int j = i % 3;
    const double over =
        std::max({lower_rad_[j] - truth.q_rad[i], truth.q_rad[i] - upper_rad_[j], 0.0});
    if (over > worst) {
      worst = over;
      worst_joint = i;
    }
  }
  summary_.max_stop_excursion_rad = std::max(summary_.max_stop_excursion_rad, worst);
  const bool past = worst > spec_.stop_tolerance_rad;
  if (past && !in_stop_) {
    std::snprintf(buf, sizeof buf, "%s %.1f deg, %.1f deg past its stop",
                  UnitName(worst_joint).c_str(), truth.q_rad[worst_joint] * kDegPerRad,
                  worst * kDegPerRad);
    Event(t, "joint_past_stop", buf);
  }
  in_stop_ = past;

  // a body part other than feet and buttocks touching anything
  const bool other = !truth.other_contacts.empty();
  if (other) ++summary_.other_contact_periods;
  if (other && !in_other_) {
    std::string names;
    for (const std::string& n : truth.other_contacts) names += (names.empty() ? "" : ", ") + n;
    Event(t, "other_contact", names);
  }
  in_other_ = other;

  // landings: the seat taking him (not seated -> seated). The pelvis's downward speed at
  // contact (the larger of this period's and the last free one's: the seat already brakes
  // it in the period it is seen) must stay within the fall threshold: a landing faster than
  // fast_descent_mps is a fall onto the seat (no_fall), with no debounce. Its peak seat force
  // over kLandingWindow_s is reported with it.
  const bool landed = seated && !was_seated_;
  if (landed) {
    ++summary_.landings;
    landing_t_s_ = t;
    landing_speed_mps_ = std::max({-vz, -prev_vz_mps_, 0.0});
    landing_peak_N_ = truth.seat_force_N;
    landing_left_s_ = kLandingWindow_s;
    summary_.max_landing_speed_mps = std::max(summary_.max_landing_speed_mps, landing_speed_mps_);
    if (landing_speed_mps_ > spec_.fast_descent_mps) {
      ++summary_.falls;
      ++summary_.hard_landings;
      std::snprintf(buf, sizeof buf, "pelvis down at %.2f m/s at seat contact (limit %.2f m/s)",
                    landing_speed_mps_, spec_.fast_descent_mps);
      Event(t, "fall_hard_landing", buf);
    }
  } else if (landing_left_s_ >= 0.0) {
    landing_peak_N_ = std::max(landing_peak_N_, truth.seat_force_N);
    landing_left_s_ -= dt;
    if (landing_left_s_ < 0.0 || !seated) {
      std::snprintf(buf, sizeof buf, "pelvis down at %.2f m/s at contact, peak seat force %.0f N",
                    landing_speed_mps_, landing_peak_N_);
      Event(landing_t_s_, "landing", buf);
      landing_left_s_ = -1.0;
    }
  }

  if (landing_left_s_ >= 0.0 || landed) {
    summary_.max_landing_seat_force_N =
        std::max(summary_.max_landing_seat_force_N, landing_peak_N_);
  }

  // COM over the support, unless seated or the bars hold him. A spell off the support is
  // counted as it goes (beyond its debounce) and judged when it ends: one that ends in the
  // seat taking him within kSeatCatchDrop_m below where it began, at a landing within the
  // fall threshold, was the seat catching him (its time moves to seat_caught_s, its event
  // becomes com_onto_seat); any other end, or the run's, leaves it counted.
  // (the 3-D body: the hands that carry, each its own: a released or reaching hand 0)
  double bars = truth.arms.force_z_N + std::abs(truth.arms.force_x_N);
  if (truth.body_3d) {
    bars = 0.0;
    for (const Eigen::Vector3d& hand : truth.hand_force_N) bars += hand.z() + std::abs(hand.x());
  }
  // (the 3-D body: the CoM's ground point outside the polygon of the loaded feet's pads)
  const bool outside = truth.body_3d ? ComOutsideFeet(truth) > 0.0
                                     : std::isnan(truth.support_heel_x_m) ||
                                           truth.com_m.x() < truth.support_heel_x_m ||
                                           truth.com_m.x() > truth.support_toe_x_m;
  const bool off_support = !seated && outside && bars < spec_.bar_support_N;
  if (off_support && std::isnan(spell_start_z_m_)) {
    spell_start_z_m_ = truth.pelvis_m.z();
    unsupported_before_spell_s_ = summary_.com_unsupported_s;
  }
  const bool unsupported =
      Persist(off_support, dt, kUnsupportedPersist_s, &unsupported_timer_);
  if (unsupported) {
    summary_.com_unsupported_s += dt;
    spell_counted_s_ += dt;
  }
  if (unsupported && !in_unsupported_) {
    std::snprintf(buf, sizeof buf, "com x %.3f m, support [%.3f, %.3f] m, bars %.0f N",
                  truth.com_m.x(), truth.support_heel_x_m, truth.support_toe_x_m, bars);
    spell_event_ =
        Event(t, "com_unsupported", buf) ? static_cast<int>(events_.size()) - 1 : -1;
  }
  if (!off_support && !std::isnan(spell_start_z_m_)) {
    // the spell ended: by the seat catching him?
    const double drop_m = spell_start_z_m_ - truth.pelvis_m.z();
    const bool caught = landed && drop_m <= kSeatCatchDrop_m &&
                        landing_speed_mps_ <= spec_.fast_descent_mps;
    if (spell_counted_s_ > 0.0) {
      const std::size_t at = spell_event_ >= 0 ? static_cast<std::size_t>(spell_event_) : 0;
      const bool have_event = spell_event_ >= 0 && at < events_.size();
      if (caught) {
        summary_.com_unsupported_s = unsupported_before_spell_s_;  // exactly as before it
        summary_.seat_caught_s += spell_counted_s_;
        ++summary_.seat_catches;
        if (have_event) events_[at].kind = "com_onto_seat";
      }
      if (have_event && landed) {
        std::snprintf(buf, sizeof buf, "; the seat took him %.1f cm lower at %.2f m/s",
                      drop_m * 100.0, landing_speed_mps_);
        events_[at].detail += buf;
      } else if (have_event) {
        events_[at].detail += "; ended off the seat";
      }
    }
    spell_start_z_m_ = kNaN;
    spell_counted_s_ = 0.0;
    spell_event_ = -1;
  }
  in_unsupported_ = unsupported;
  was_seated_ = seated;
  prev_vz_mps_ = vz;
}

std::vector<Verdict> Oracle::Verdicts() const {
  std::vector<Verdict> out;
  const OracleSummary& s = summary_;
  if (pass_.standing_reached_by_s) {
    const double limit = *pass_.standing_reached_by_s;
    out.push_back({"standing_reached_by_s",
                   !std::isnan(s.first_standing_s) && s.first_standing_s <= limit,
                   s.first_standing_s, limit, "s"});
  }
  auto flag = [&](const char* name, const std::optional<bool>& want, bool holds, double value,
                  double limit, const char* unit) {
    if (!want) return;
    out.push_back({name, holds == *want, value, limit, unit});
  };
  flag("seated_at_end", pass_.seated_at_end, s.seated_flexed, s.seated_flexed ? 1.0 : 0.0, 1.0, "");
  flag("no_fall", pass_.no_fall, s.falls == 0, s.falls, 0.0, "events");
  flag("hoist_never_loaded", pass_.hoist_never_loaded, s.max_hoist_N <= spec_.hoist_loaded_N,
       s.max_hoist_N, spec_.hoist_loaded_N, "N");
  flag("joints_within_stops", pass_.joints_within_stops,
       s.max_stop_excursion_rad <= spec_.stop_tolerance_rad, s.max_stop_excursion_rad,
       spec_.stop_tolerance_rad, "rad");
  flag("no_other_contact", pass_.no_other_contact, s.other_contact_periods == 0,
       s.other_contact_periods, 0.0, "periods");
  flag("com_supported", pass_.com_supported, s.com_unsupported_s <= 0.0, s.com_unsupported_s, 0.0,
       "s");
  flag("no_transfer_started", pass_.no_transfer_started, std::isnan(s.transfer_started_s),
       std::isnan(s.transfer_started_s) ? kNaN : s.transfer_started_s, 0.0, "s");
  if (pass_.cop_pct_within) {
    const auto r = *pass_.cop_pct_within;
    double excess = kNaN;
    if (!std::isnan(s.min_cop_pct_standing)) {
      excess = std::max({r[0] - s.min_cop_pct_standing, s.max_cop_pct_standing - r[1], 0.0});
    }
    // (a COP exactly on the toe or heel pad, all the load on it, computes as 100 % or 0 %
    // within rounding: 1e-6 % is 2 nm of a 23 cm polygon, not a COP outside the feet)
    constexpr double kRoundingPct = 1e-6;
    out.push_back({"cop_pct_within", !std::isnan(excess) && excess <= kRoundingPct, excess, 0.0,
                   "% beyond range"});
  }
  if (judge_reaction_) {
    out.push_back(
        {"reaction_performed", s.reaction_mismatch_s <= 0.0, s.reaction_mismatch_s, 0.0, "s"});
  }
  if (pass_.max_seat_force_N) {
    out.push_back({"max_seat_force_N", s.max_seat_force_N <= *pass_.max_seat_force_N,
                   s.max_seat_force_N, *pass_.max_seat_force_N, "N"});
  }
  return out;
}

}  // namespace halemu::emu
