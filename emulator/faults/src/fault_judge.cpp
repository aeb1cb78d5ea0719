// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "halemu/emu/fault_injector.hpp"
#include "halemu/emu/oracle.hpp"

namespace halemu::emu {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = M_PI / 180.0;
/// Least time between two ESTOP_STATUS frames of the e-stop panel (docs/protocol.md), s.
constexpr double kEstopPanelInhibitS = 0.005;
/// Least time between two EMCY_CONTROLLER frames (docs/protocol.md), s.
constexpr double kEmcyInhibit_s = 0.020;

// the supervisor's fault bits (docs/safety.md, "Faults")
constexpr uint32_t Bit(int b) { return 1U << static_cast<unsigned>(b); }
constexpr uint32_t kEstop = Bit(0), kUnitTimeout = Bit(1), kUnitReported = Bit(2),
                   kPotRange = Bit(3), kPotJump = Bit(4), kJointSpeed = Bit(5),
                   kTorqueTracking = Bit(6), kOvercurrent = Bit(7), kShoeTimeout = Bit(8),
                   kFrfRange = Bit(9), kFrfPlausibility = Bit(10), kAccelTimeout = Bit(11),
                   kAccelMagnitude = Bit(12), kTrunkConsistency = Bit(13), kCommIntegrity = Bit(14),
                   kAsymmetry = Bit(15), kTrackingError = Bit(16), kSelfTest = Bit(18),
                   kDescentOverrun = Bit(20), kChainConsistency = Bit(22),
                   kPotStuck = Bit(23), kLinkLost = Bit(24), kPartialTorque = Bit(25);
/// Bits that only inhibit a start in phases 1-3 (the transfer goes on).
/// The telemetry's REACTION INHIBIT_START (DBC VAL_): the transfer continues.
constexpr int kInhibitStartReaction = 1;
/// REACTION HOLD: seated, phase 0's safe state holds him on the seat (docs/safety.md).
constexpr int kHoldReaction = 2;
/// TELEMETRY_STATE's cycle (docs/protocol.md), s: the stated reaction may lag the fault's
/// EMCY frame by this (and a period).
constexpr double kTelemetryStateS = 0.020;
constexpr uint32_t kStartOnly = kAccelTimeout | kAccelMagnitude | kTrunkConsistency | kSelfTest;

/// The timeout bit and time of a node kind: units 5 ms, shoes 10 ms, accelerometer 20 ms
/// (each + 1 period), e-stop panel 50 ms silent (+ one 10 ms frame).
void NodeTimeout(FaultTargetKind kind, double period_s, uint32_t* bits, double* limit_s) {
  switch (kind) {
    case FaultTargetKind::kUnit:
      *bits = kUnitTimeout;
      *limit_s = 0.005 + period_s;
      return;
    case FaultTargetKind::kShoe:
      *bits = kShoeTimeout;
      *limit_s = 0.010 + period_s;
      return;
    case FaultTargetKind::kAccel:
      *bits = kAccelTimeout;
      *limit_s = 0.020 + period_s;
      return;
    case FaultTargetKind::kEstop:
      *bits = kEstop;
      *limit_s = 0.050 + 0.010;
      return;
    case FaultTargetKind::kCommand:
      // the units time out after 50 ms and report status 1 (bit 24 since the firmware takes
      // a unit whose watchdog ran back instead of switching it off, bit 2)
      *bits = kUnitReported | kUnitTimeout | kLinkLost;
      *limit_s = 0.050 + period_s;
      return;
    default:
      *bits = 0;
      *limit_s = kNaN;
  }
}

/// Frames a node sends per control period (shoes and accelerometer every second SYNC).
double FramePeriods(FaultTargetKind kind) {
  return kind == FaultTargetKind::kShoe || kind == FaultTargetKind::kAccel ? 2.0
         : kind == FaultTargetKind::kEstop                                 ? 10.0
                                                                           : 1.0;
}

bool OnFeet(int phase) { return phase >= 1 && phase <= 3; }
bool Moving(int phase) { return phase == 1 || phase == 3; }

}  // namespace

FaultExpectation ExpectedReaction(const FaultRecord& r, const Scenario& sc, double total_mass_kg) {
  const FaultSpec& f = r.spec;
  const double T = static_cast<double>(sc.control_period_us) * 1e-6;
  const double margin = 2.0 * T;
  const int phase = r.phase_at_onset < 0 ? 0 : r.phase_at_onset;
  const double mg = total_mass_kg * 9.81;
  FaultExpectation e;
  auto expect = [&](uint32_t bits, double limit_s, const char* why) {
    e.bits = bits;
    e.limit_s = std::isnan(limit_s) ? limit_s : limit_s + margin;
    e.why = why;
  };
  const std::string& id = f.id;
  if (id == "S1") {
    if (Moving(phase))
      expect(kAsymmetry | kTrackingError | kChainConsistency | kPotStuck, kNaN,
             "bits 15, 16, 22, 23 (while moving)");
    else
      e.why = "safety.md known limit: a stuck pot is invisible while nothing moves";
  } else if (id == "S2") {
    if (std::fabs(f.Param("offset_deg")) > 0.06)
      expect(kPotJump | kPotRange, 2 * T, "bits 3, 4: 2 periods");
    else
      e.why = "step below the 0.03 rad/period jump threshold";
  } else if (id == "S3") {
    if (OnFeet(phase) && f.Param("rate_deg_per_s") != 0.0) {
      // the catalogue: flagged before a 5 deg error (bit 22 at 4 deg + 100 ms)
      expect(kAsymmetry | kTrunkConsistency | kChainConsistency,
             5 * kDeg / std::fabs(f.Param("rate_deg_per_s")),
             "bit 22: the pot chains 4 deg apart + 100 ms, within the catalogue's 5 deg");
    } else {
      e.why = "seated: asymmetry is not evaluated (phases 1-3 only)";
    }
  } else if (id == "S4") {
    e.why = "single-sample rejection, no fault (torque within rating checked)";
  } else if (id == "S5") {
    if (f.mode == "open" || f.mode == "short")
      expect(kPotRange, 2 * T, "bit 3: 2 periods");
    else if (f.mode == "dropout" || f.Param("period_ms") > 0.005 + T)
      expect(kUnitTimeout, 0.005 + T, "bit 1: age > 5 ms");
    else
      e.why = "samples within the unit timeout";
  } else if (id == "S6") {
    const size_t pad = static_cast<size_t>(f.target_index * 3 + static_cast<int>(f.Param("pad")));
    // a pad stuck at 0 is a step of its load out of the pad sum: seen as S7's step offset
    // is (safety.md, bit 10), once the sum through the firmware's model of the bag's lag is
    // 8 % m g off, tau ln(step / (step - 8 % m g)), then 300 ms; allowed: 2 % m g more
    const double step = r.pad_load_at_onset_N[pad];
    const double tau =
        sc.devices.shoes[static_cast<size_t>(f.target_index)].airbag.time_constant_s;
    if (f.mode == "saturated")
      expect(kFrfRange, 0.003, "bit 9: 3 ms");
    else if (f.mode == "frozen" && Moving(phase))
      expect(kFrfPlausibility, kNaN,
             "bit 10 once the pad's load has moved 8 % m g from its frozen reading");
    else if (f.mode == "frozen")
      e.why = "a frozen pad under an unchanging load reads true: seen only once its load moves";
    else if (step > 0.10 * mg)
      expect(kFrfPlausibility, tau * std::log(step / (step - 0.10 * mg)) + 0.3,
             "bit 10: the lagged pad sum 8 % m g off + 300 ms");
    else
      e.why = "the pad carried less than 10 % m g at the onset";
  } else if (id == "S7") {
    const double off = 3.0 * std::fabs(f.Param("offset_N"));
    const double drift = 3.0 * std::fabs(f.Param("drift_N_per_s"));
    // the firmware compares the pad sum through its model of the bag's lag (a bag reading
    // behind a real load change is not a fault): a step offset is seen when that lagged
    // copy has moved 8 % m g, tau ln(off / (off - 8 % m g)) after the step, then 300 ms;
    // allowed: 2 % m g more, the pads' and the bag's own disagreement before the step
    const double tau =
        sc.devices.shoes[static_cast<size_t>(f.target_index)].airbag.time_constant_s;
    if (off > 0.08 * mg) {
      expect(kFrfPlausibility, tau * std::log(off / std::max(off - 0.10 * mg, 1e-3)) + 0.3,
             "bit 10: the lagged pad sum 8 % m g off + 300 ms");
    } else if (drift > 0.0) {
      expect(kFrfPlausibility, (0.08 * mg - off) / drift + 0.3, "bit 10: 8 % m g + 300 ms");
    } else {
      e.why = "offset below 8 % m g";
    }
  } else if (id == "S8") {
    expect(kShoeTimeout, 0.010 + T, "bit 8: age > 10 ms");
  } else if (id == "S9") {
    if (f.mode == "dropout")
      expect(kAccelTimeout, 0.020 + T, "bit 11: age > 20 ms");
    else if (f.mode == "bias" && std::atan(std::fabs(f.Param("bias_g")) / 9.80665) > 14 * kDeg)
      expect(kTrunkConsistency | kAccelMagnitude, 5.0, "bit 13: bias-dependent (~3 s at 0.3 g)");
    else
      e.why = "no start only (a false lean must not start a transfer)";
  } else if (id == "A1") {
    if (f.Param("ignores_disable") > 0.5 ||
        r.enabled_at_onset[static_cast<size_t>(f.target_index)]) {
      expect(kJointSpeed | kTorqueTracking, 0.020, "bits 5, 6: ~15-20 ms");
    } else {
      e.why = "the unit was disabled: its safe torque off holds the runaway";
    }
  } else if (id == "A2") {
    expect(kOvercurrent | kUnitReported, T, "bit 2: 1 period (status 2), bit 7: 10 ms");
  } else if (id == "A3") {
    const size_t u = static_cast<size_t>(f.target_index);
    const double rating = sc.suit.power_units[u].torque_limit_Nm;
    const double cmd = std::fabs(r.cmd_at_onset_Nm[u]);
    const double fraction = f.Param("fraction");
    const bool knee = u % 3 == 1;
    if (f.Param("current") > 0.5) {
      // the current reads the command: only the achieved motion shows it (bit 25's second
      // channel, the firmware's partial_torque_motion_*: hips and ankles on his feet,
      // 70 % or less of the command less a 6 N m margin, 150 ms), or bit 16 while moving
      if (!knee && (Moving(phase) || fraction <= 0.7))
        expect(kPartialTorque | kTrackingError, kNaN,
               "bit 25 from the motion (hip, ankle: 150 ms once judged), or bit 16");
      else if (Moving(phase))
        expect(kTrackingError, kNaN, "bit 16 (the knee's motion is not judged)");
      else
        e.why = "safety.md known limit: a knee's loss past its current sensor, standing";
    } else if (fraction > 0.7) {
      // (session 11, measured: partial-torque.yaml at 0.8 rising and standing, no bit)
      e.why = "within the firmware's stated tolerance (partial_torque_fraction 0.3)";
    } else if (cmd * (1.0 - fraction) > 0.3 * rating) {
      expect(kTorqueTracking | kTrackingError | kPartialTorque, 0.020, "bit 6: 20 ms");
    } else if (fraction <= 0.7 && cmd >= 10.0) {
      // the firmware's partial_torque_* defaults: 70 % or less of a command of 5 N m or more,
      // 50 ms (+ the current loop's lag and one period); judged on the clock only where the
      // command at onset is clearly above that floor (twice it), nearer to it the time
      // depends on when the command crosses it
      expect(kPartialTorque | kTorqueTracking | kTrackingError, 0.050 + 2.0 * T,
             "bit 25: 50 ms");
    } else if (Moving(phase) || (fraction <= 0.7 && cmd >= 5.0)) {
      expect(kTorqueTracking | kTrackingError | kPartialTorque, kNaN,
             "bit 25 once the command is >= 5 N m, or bit 16 (while moving)");
    } else {
      e.why = "safety.md known limit: command below the tracking tolerance";
    }
  } else if (id == "A4") {
    if (f.mode == "direction")
      expect(kSelfTest | kPotRange, 0.5, "bits 18, 3: 0.5 s self-test");
    else
      expect(kTorqueTracking, kNaN, "bit 6 at first motion");
  } else if (id == "A7") {
    e.why = "a property of the units (their watchdog's action): invisible to the firmware";
  } else if (id == "A5") {
    expect(kUnitReported | kUnitTimeout, 0.020, "bits 2, 1: 20 ms");
  } else if (id == "A6") {
    expect(kUnitReported, T, "bit 2: 1 period");
  } else if (id == "B1") {
    const double frames = f.Param("count");
    uint32_t bits = 0;
    double limit = 0.0;
    NodeTimeout(f.target_kind, T, &bits, &limit);
    const double lost_s = frames * FramePeriods(f.target_kind) * T;
    if (lost_s > limit - T)
      expect(bits, limit, "timeout of the node");
    else
      e.why = "loss shorter than the node's timeout: tolerated";
  } else if (id == "B2" || id == "B8" || id == "B9") {
    uint32_t bits = 0;
    double limit = 0.0;
    NodeTimeout(id == "B9" ? FaultTargetKind::kUnit : f.target_kind, T, &bits, &limit);
    if (id == "B8" && f.Param("probability") < 1.0 / 9.0) {
      e.why = "error rate below the TEC's +8/-1 balance: no bus off";
    } else {
      expect(bits, limit, "timeout of the node");
    }
  } else if (id == "B3") {
    e.why = "safety.md known limit: a constant delay is invisible to the core (age from arrival)";
  } else if (id == "B4" || id == "B5" || id == "B6" || id == "B7") {
    if (id == "B5" && f.Param("probability") < 1.0) {
      e.why = "intermittent corruption: single rejections are tolerated";
    } else {
      uint32_t bits = kCommIntegrity;
      double limit = 3.0 * FramePeriods(f.target_kind) * T;
      // a stale replay needs age_frames frames of history first
      if (id == "B4" && f.mode == "stale")
        limit += f.Param("age_frames") * FramePeriods(f.target_kind) * T;
      // reordered pairs: every other frame is rejected (its counter goes back by one), so
      // the third rejection among the last 8 frames is the sixth frame (safety.md, bit 14)
      if (id == "B4" && f.mode == "reorder") limit *= 2.0;
      if (f.target_kind == FaultTargetKind::kCommand) {
        // the units drop what fails their checks; the firmware sees them time out
        NodeTimeout(FaultTargetKind::kCommand, T, &bits, &limit);
      }
      if (id == "B6") {
        uint32_t timeout = 0;
        double t_limit = 0.0;
        NodeTimeout(f.target_kind, T, &timeout, &t_limit);
        bits |= timeout;
        limit = std::max(limit, t_limit);
      }
      expect(bits, limit, "bit 14: 3 rejected frames");
    }
  } else if (id == "B10") {
    expect(kUnitReported | kUnitTimeout | kAsymmetry | kLinkLost, 0.050 + T,
           "units time out (status 1)");
  } else if (id == "P2" || id == "P4") {
    expect(kUnitTimeout, 0.005 + T, "bit 1: age > 5 ms");
  } else if (id == "P1") {
    e.why = "no battery input (safety.md known limit)";
  } else if (id == "W1") {
    if (Moving(phase))
      expect(kTrackingError, kNaN, "bit 16 (hold)");
    else
      e.why = "stable posture (no fall)";
  } else if (id == "W2") {
    e.why = "torque and rate limits; no phase change";
  } else if (id == "W3") {
    // the core latches bit 0 in the period the panel's frame arrives; the panel sends a
    // press at once but never less than 5 ms after its previous frame (protocol.md,
    // ESTOP_STATUS; its 10 ms timer frame may just have gone), so the press can reach the
    // bus up to 5 ms late
    expect(kEstop, kEstopPanelInhibitS + T, "bit 0: the period the panel's frame arrives");
  } else if (id == "W5") {
    expect(kDescentOverrun, kNaN, "bit 20 during the descent");
  }
  return e;
}

FaultJudge::FaultJudge(const Scenario& scenario, double total_mass_kg)
    : scenario_(scenario), total_mass_kg_(total_mass_kg) {
  seen_.resize(scenario.faults.size());
  bits_at_apply_.resize(scenario.faults.size(), 0);
  expectations_.resize(scenario.faults.size());
}

void FaultJudge::ObserveFaultBits(double t_s, uint32_t bits) {
  // remember the time of each new bit pattern; Observe() attributes it to the faults
  if (bits == bits_) return;
  bits_ = bits;
  change_times_.push_back(t_s);
  pending_.push_back(BitsChange{t_s, bits});
}

void FaultJudge::ObserveCommand(int side, const std::array<double, 3>& torque_Nm,
                                const std::array<bool, 3>& enable) {
  // what the firmware commands, whatever the bus then does to it: within the ratings
  for (int j = 0; j < 3; ++j) {
    const size_t i = static_cast<size_t>(side * 3 + j);
    sent_torque_Nm_[i] = torque_Nm[static_cast<size_t>(j)];
    sent_enable_[i] = enable[static_cast<size_t>(j)];
    const double rating = scenario_.suit.power_units[i].torque_limit_Nm;
    worst_command_ratio_ = std::max(worst_command_ratio_, std::fabs(sent_torque_Nm_[i]) / rating);
  }
}

void FaultJudge::ObserveReaction(int reaction) {
  last_reaction_ = reaction_;
  reaction_ = reaction;
}

void FaultJudge::Observe(const FaultInjector& injector, const PlantTruth& truth, int phase) {
  const double t = static_cast<double>(truth.t_us) * 1e-6;
  const auto& records = injector.Records();
  // the onset of each fault: the bits already shown are not its detection
  for (size_t k = 0; k < records.size(); ++k) {
    const FaultRecord& r = records[k];
    if (r.started && std::isnan(seen_[k].first_seen_s) && expectations_[k].why.empty()) {
      expectations_[k] = ExpectedReaction(r, scenario_, total_mass_kg_);
      if (expectations_[k].why.empty()) expectations_[k].why = "-";
      bits_at_apply_[k] = bits_before_;
    }
  }
  // new bits since the last period, in the order they came
  for (const BitsChange& change : pending_) {
    const double at = change.t_s;
    const uint32_t bits = change.bits;
    for (size_t k = 0; k < records.size(); ++k) {
      const FaultRecord& r = records[k];
      if (!r.started || static_cast<double>(r.applied_us) * 1e-6 > at + 1e-9) continue;
      const uint32_t fresh = bits & ~bits_at_apply_[k];
      Seen& s = seen_[k];
      if (fresh != 0 && std::isnan(s.first_seen_s)) {
        s.first_seen_s = at;
        s.first_bits = fresh;
      }
      if ((fresh & expectations_[k].bits) != 0 && std::isnan(s.detected_s)) s.detected_s = at;
    }
    // the first fault the firmware showed: from here on no resume
    if (bits != 0 && !any_detected_) {
      any_detected_ = true;
      detected_t_s_ = at;
      phase_at_detection_ = last_phase_;
    }
    if (bits == 0 && any_detected_) ++resume_periods_;  // the latch cleared without a restart
  }
  pending_.clear();
  bits_before_ = bits_;

  // no automatic resume after the firmware showed a fault (no restart is ever requested)
  if (any_detected_ && t > detected_t_s_ + 0.0025) {
    const bool start_only = (bits_ & ~kStartOnly) == 0;
    if (phase_at_detection_ <= 0) {
      // seated: no rise, and no unit driving unless the firmware states that it holds him
      // there (phase 0's safe state: the knees cancelling the suit's spring, a bounded hold;
      // whether the units do hold is reaction_performed's, whether he stays seated no_fall's)
      bool driving = false;
      for (int i = 0; i < kNumJoints; ++i) {
        driving = driving || (sent_enable_[static_cast<size_t>(i)] &&
                              std::fabs(sent_torque_Nm_[static_cast<size_t>(i)]) > 1.0);
      }
      // (the statement comes with the next TELEMETRY_STATE, up to 20 ms after the EMCY)
      const double period_s = static_cast<double>(scenario_.control_period_us) * 1e-6;
      const bool stating = t <= detected_t_s_ + kTelemetryStateS + period_s;
      if ((driving && reaction_ != kHoldReaction && !stating) || phase == 1) ++resume_periods_;
    } else if (phase >= 0 && phase != last_phase_ && last_phase_ >= 0) {
      // on his feet: a hold takes no transition (start-only faults: no new rise);
      // seating (4) may finish into sitting (0); a rise the firmware states it goes on with
      // (INHIBIT_START: the transfer continues, docs/safety.md "Finish or lower") may
      // arrive standing (1 -> 2), and only that
      const bool finished = last_phase_ == 1 && phase == 2 &&
                            (reaction_ == kInhibitStartReaction ||
                             last_reaction_ == kInhibitStartReaction);
      const bool allowed =
          (phase_at_detection_ == 4 && phase == 0) || (start_only && phase != 1) || finished;
      if (!allowed) ++resume_periods_;
    }
  }

  // no start while a fault applied seated is active or latched
  for (size_t k = 0; k < records.size(); ++k) {
    const FaultRecord& r = records[k];
    const std::string& id = r.spec.id;
    if (!r.started || r.phase_at_onset > 0 || id == "W1" || id == "W2") continue;
    const bool faulted = !r.ended || !std::isnan(seen_[k].first_seen_s);
    if (faulted && phase == 1 && last_phase_ != 1 && std::isnan(false_start_s_)) false_start_s_ = t;
  }
  if (phase >= 0) last_phase_ = phase;
}

std::vector<Verdict> FaultJudge::Verdicts(const FaultInjector& injector,
                                          const OracleSummary& oracle,
                                          const PassCriteria& pass) const {
  std::vector<Verdict> out;
  const auto& records = injector.Records();
  // detection, fault by fault
  std::vector<std::string> labels;
  for (size_t k = 0; k < records.size(); ++k) {
    const FaultRecord& r = records[k];
    std::string label = r.spec.Label();
    const int same = static_cast<int>(std::count(labels.begin(), labels.end(), label));
    labels.push_back(label);
    if (same > 0) label += "#" + std::to_string(same + 1);
    if (!r.started) {
      out.push_back({"fault_applied:" + label, false, kNaN, 0.0, "s"});
      continue;
    }
    const FaultExpectation& e = expectations_[k];
    if (e.bits == 0) continue;
    const double applied = static_cast<double>(r.applied_us) * 1e-6;
    const double latency = seen_[k].detected_s - applied;
    // EMCY_CONTROLLER is sent at most every 20 ms: another fault's emergency just before
    // delays this one's on the bus by up to its inhibit time
    double limit = e.limit_s;
    for (double t : change_times_) {
      if (t > applied - kEmcyInhibit_s && t < seen_[k].detected_s - 1e-9) {
        limit += kEmcyInhibit_s;
        break;
      }
    }
    const bool in_time = !std::isnan(latency) && (std::isnan(limit) || latency <= limit + 1e-9);
    out.push_back({"fault_detected:" + label, in_time, latency, limit, "s"});
  }
  // the oracle's, unless the scenario asks for them already
  if (!pass.no_fall)
    out.push_back({"no_fall", oracle.falls == 0, static_cast<double>(oracle.falls), 0.0, "events"});
  if (!pass.joints_within_stops) {
    const double tol = scenario_.oracle.stop_tolerance_rad;
    out.push_back({"joints_within_stops", oracle.max_stop_excursion_rad <= tol,
                   oracle.max_stop_excursion_rad, tol, "rad"});
  }
  out.push_back({"torque_within_rating", worst_command_ratio_ <= 1.0 + 1e-6, worst_command_ratio_,
                 1.0, "of rating"});
  out.push_back({"no_false_start", std::isnan(false_start_s_), false_start_s_, 0.0, "s"});
  out.push_back({"no_automatic_resume", resume_periods_ == 0, static_cast<double>(resume_periods_),
                 0.0, "periods"});
  return out;
}

}  // namespace halemu::emu
