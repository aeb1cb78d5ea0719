// SPDX-License-Identifier: MIT
#include "halemu/fw/controller.hpp"

#include <cmath>

namespace halemu::fw {
namespace {

constexpr float kPi = 3.14159265359F;
constexpr float kUsToS = 1.0e-6F;

// Faults that only forbid the next start: the signals are not used by the control law of
// phases 1-4 (accelerometer) or the check only concerns the seated start (self-test).
constexpr uint32_t kStartOnlyFaults =
    kFaultAccelTimeout | kFaultAccelMagnitude | kFaultTrunkConsistency | kFaultSelfTest;
// Faults that make the COP unusable.
constexpr uint32_t kCopFaults =
    kFaultShoeTimeout | kFaultFrfRange | kFaultFrfPlausibility;
// Faults that in phase 4 stop the decay and hold (everything else lets the decay finish).
constexpr uint32_t kSeatingHoldFaults = kFaultDescentOverrun;

float Clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
float Abs(float x) { return x < 0.0F ? -x : x; }
bool Finite(float x) { return std::isfinite(x); }
uint8_t Bit(int i) { return static_cast<uint8_t>(1U << static_cast<unsigned>(i)); }

// Moves `x` towards `target` by at most `step`.
float Slew(float x, float target, float step) {
  return x + Clamp(target - x, -step, step);
}

// Model hip height above the ankle axis, mean of the legs: l1 cos(phi1) + l2 cos(phi2).
float HipHeight(const Params& p, const std::array<float, kNumJoints>& angle_rad) {
  float sum = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const float ankle = angle_rad[JointIndex(side, kAnkle)];
    const float knee = angle_rad[JointIndex(side, kKnee)];
    sum += p.shank_length_m * std::cos(ankle) + p.thigh_length_m * std::cos(ankle - knee);
  }
  return 0.5F * sum;
}

// Sign of each joint type in the pot chain's trunk angle, ankle - knee + hip (hip, knee, ankle).
constexpr std::array<float, kJointsPerLeg> kChainSign{1.0F, -1.0F, 1.0F};

// One leg's pot chain, ankle - knee + hip: the trunk angle with that foot flat (kChainSign's
// sum, written out in this order wherever it is taken).
float PotChainRad(const std::array<float, kNumJoints>& angle_rad, int side) {
  return angle_rad[JointIndex(side, kAnkle)] - angle_rad[JointIndex(side, kKnee)] +
         angle_rad[JointIndex(side, kHip)];
}

// What the sensor stage derives for the rest of the period.
struct Derived {
  std::array<float, kNumJoints> angle_rad{};    // substituted where a pot is lost
  std::array<bool, kNumJoints> angle_ok{};      // own or substituted angle available
  std::array<bool, kNumJoints> own_angle{};     // own pot valid
  std::array<float, kNumJoints> speed_rad_s{};
  CopEstimate cop{};
  bool cop_ok = false;                          // both shoes healthy and enough load
  float x_cop_speed_mps = 0.0F;
  std::array<float, kNumSides> com_x_m{};        // model CoM (13) in each leg's posture, m
  std::array<float, kNumSides> com_speed_mps{};  // its filtered rate, m/s
  float pots_trunk_rad = 0.0F;
  uint32_t active_bits = 0;                     // conditions present this period (unlatched)
  uint8_t active_joint_mask = 0;
  uint8_t active_unit_mask = 0;                 // of those, faults of the unit itself
  uint8_t active_shoe_mask = 0;
};

// The reactions implied by the latched faults in the current phase.
struct ReactionPlan {
  Reaction reaction = Reaction::kNone;
  bool hold = false;
  bool torque_off = false;
  bool inhibit_start = false;
  bool lower = false;  ///< the hold lowers him onto the seat (phases 1 and 3)
  uint8_t joint_off_mask = 0;
};

// (6) the mean knee at the descent target's seated angle, or (6') the model hip height back
// within seat_height_margin_m of its height when the seat was learnt: where the seat should be
bool NearSeat(const Params& p, const Derived& d, const State& s) {
  const float th4 = 0.5F * (s.knee_plan[kLeft].end_rad + s.knee_plan[kRight].end_rad) -
                    p.seat_knee_margin_rad;
  const float knee = 0.5F * (d.angle_rad[JointIndex(kLeft, kKnee)] +
                             d.angle_rad[JointIndex(kRight, kKnee)]);
  const bool low =
      HipHeight(p, d.angle_rad) < s.hip_height_at_rise_start_m + p.seat_height_margin_m;
  return knee > th4 || low;
}

// Both shoes give a load this period.
bool ShoesHealthy(const Derived& d, const State& s) {
  return s.shoe[kLeft].has_sample && s.shoe[kRight].has_sample && d.active_shoe_mask == 0 &&
         s.supervisor.shoe_fault_mask == 0;
}

// The seat carries him: both shoes healthy and their pads' sum seat_frf_drop_fraction of his
// weight below `most_N`, the most they carried since the seat was looked for. A posture alone
// is no evidence: without a chair the descent reaches the seat's height too
bool SeatCarries(const Params& p, const Derived& d, const State& s, float most_N) {
  return ShoesHealthy(d, s) &&
         d.cop.total_N < most_N - p.seat_frf_drop_fraction * p.total_mass_kg * p.gravity_mps2;
}

// --- sensing -------------------------------------------------------------------------

void ProcessJoints(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d) {
  const float dt_s = static_cast<float>(dt_us) * kUsToS;
  const float speed_tau = TimeConstantFromCutoff(p.joint_speed_cutoff_Hz);
  for (int j = 0; j < kNumJoints; ++j) {
    const PowerUnitInput& u = in.power_unit[j];
    JointState& js = s->joint[j];
    // rejected frames reported by the platform layer, counted over the unit's last frames
    if (js.comm.Update(u.fresh || u.comm_error, u.comm_error, p.comm_error_window_frames,
                       p.comm_error_limit)) {
      d->active_bits |= kFaultCommIntegrity;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    js.since_accept_us += dt_us;
    // a new sample: range, then plausibility of the step from the last accepted one
    if (u.fresh && !u.comm_error && u.age_us <= p.unit_timeout_us) {
      const float angle = DecodePot(u.pot_counts, p.pot_offset_counts[j],
                                    p.pot_scale_rad_per_count[j]);
      const int type = j % kJointsPerLeg;
      const bool counts_ok = u.pot_counts >= p.pot_counts_min && u.pot_counts <= p.pot_counts_max;
      const bool rom_ok = angle >= p.joint_min_rad[type] && angle <= p.joint_max_rad[type];
      const float periods = static_cast<float>(js.since_accept_us) /
                            static_cast<float>(p.control_period_us);
      const float allowed = p.pot_jump_max_rad * (periods > 1.0F ? periods : 1.0F);
      const bool step_ok = !js.has_angle || Abs(angle - js.angle_rad) <= allowed;
      if (counts_ok && rom_ok && step_ok) {
        js.angle_rad = angle;
        js.has_angle = true;
        js.since_accept_us = 0;
        js.rejected = 0;
      } else {
        ++js.rejected;
        js.last_reject_range = !(counts_ok && rom_ok);
      }
    }
    // persistent rejection: the pot is faulty
    if (js.rejected >= p.pot_reject_limit) {
      d->active_bits |= js.last_reject_range ? kFaultPotRange : kFaultPotJump;
      d->active_joint_mask |= Bit(j);
    }
    // the unit fell silent
    if (u.age_us > p.unit_timeout_us || js.since_accept_us > p.unit_timeout_us) {
      if (u.age_us > p.unit_timeout_us) {
        d->active_bits |= kFaultUnitTimeout;
        d->active_unit_mask |= Bit(j);
      }
      d->active_joint_mask |= Bit(j);
    }
    d->own_angle[j] = js.has_angle && (d->active_joint_mask & Bit(j)) == 0 &&
                      (s->supervisor.joint_fault_mask & Bit(j)) == 0;
    // filtered speed of the accepted angle (none before the first accepted sample: priming
    // the filter on the initial 0 rad would read the first real angle as a huge speed)
    if (js.has_angle) {
      d->speed_rad_s[j] = js.speed.Update(js.angle_rad, dt_s, speed_tau);
    } else {
      js.speed.Reset();
      d->speed_rad_s[j] = 0.0F;
    }
  }
  // a stuck pot in a transfer: still while its twin moves (the legs move together along
  // the plan). Not under a stop: held still, the legs no longer move together, and a twin
  // whose own pot drifts (S3) would make this one, healthy and held, look stuck
  const bool transfer = (s->phase == Phase::kSitToStand || s->phase == Phase::kStandToSit) &&
                        !s->hold;
  for (int j = 0; j < kNumJoints; ++j) {
    JointState& js = s->joint[j];
    const int twin = (j + kJointsPerLeg) % kNumJoints;
    if (!transfer || !d->own_angle[j] || !d->own_angle[twin]) {
      js.still_window = false;
      continue;
    }
    const float angle = js.angle_rad;
    const float twin_angle = s->joint[twin].angle_rad;
    if (!js.still_window || Abs(angle - js.still_from_rad) > p.pot_stuck_band_rad) {
      js.still_window = true;
      js.still_from_rad = angle;
      js.still_twin_from_rad = twin_angle;
    } else if (Abs(twin_angle - js.still_twin_from_rad) > p.pot_stuck_twin_motion_rad) {
      d->active_bits |= kFaultPotStuck;
      d->active_joint_mask |= Bit(j);
      d->own_angle[j] = false;
    }
  }
  // substitute a lost pot. Both feet flat under one pelvis, the two legs' pot chains give
  // the same trunk angle (ankle - knee + hip, conventions), so a lost angle is the same
  // joint of the other leg corrected by how this leg's other two joints differ from that
  // leg's: x_j = x_o - c_x sum_y c_y (y_j - y_o), c = (+1, -1, +1) for hip, knee, ankle.
  // That needs this leg's other two pots and all three of the other leg; with fewer, the
  // other leg's same joint alone (the legs move together). The twin alone let a standing
  // knee whose own pot was lost drift 7 deg into hyperextension unseen while the other knee
  // stood straight (phases campaign, S2 / S5 on a knee: 2 deg past its stop)
  for (int j = 0; j < kNumJoints; ++j) {
    const int other = (j + kJointsPerLeg) % kNumJoints;
    const int side = j / kJointsPerLeg;
    const int type = j % kJointsPerLeg;
    if (d->own_angle[j]) {
      d->angle_rad[j] = s->joint[j].angle_rad;
      d->angle_ok[j] = true;
    } else if (d->own_angle[other]) {
      float angle_rad = s->joint[other].angle_rad;
      float speed_rad_s = d->speed_rad_s[other];
      bool chain = true;
      float sum_angle_rad = 0.0F;
      float sum_speed_rad_s = 0.0F;
      for (int y = 0; y < kJointsPerLeg; ++y) {
        if (y == type) continue;
        const int mine = JointIndex(side, y);
        const int theirs = JointIndex(1 - side, y);
        chain = chain && d->own_angle[mine] && d->own_angle[theirs];
        sum_angle_rad += kChainSign[y] * (s->joint[mine].angle_rad - s->joint[theirs].angle_rad);
        sum_speed_rad_s += kChainSign[y] * (d->speed_rad_s[mine] - d->speed_rad_s[theirs]);
      }
      if (chain) {
        angle_rad -= kChainSign[type] * sum_angle_rad;
        speed_rad_s -= kChainSign[type] * sum_speed_rad_s;
      }
      d->angle_rad[j] = angle_rad;
      d->speed_rad_s[j] = speed_rad_s;
      d->angle_ok[j] = true;
    } else {
      d->angle_rad[j] = s->joint[j].angle_rad;
      d->angle_ok[j] = false;
    }
  }
}

void ProcessShoes(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d) {
  const float weight_N = p.total_mass_kg * p.gravity_mps2;
  std::array<float, kNumSides * kPadsPerShoe> frf{};
  for (int side = 0; side < kNumSides; ++side) {
    const ShoeInput& sh = in.shoe[side];
    ShoeState& ss = s->shoe[side];
    // rejected frames over the shoe's last frames (it reports every second period: a
    // period without a frame is not a good frame)
    if (ss.comm.Update(sh.fresh || sh.comm_error, sh.comm_error, p.comm_error_window_frames,
                       p.comm_error_limit)) {
      d->active_bits |= kFaultCommIntegrity;
      d->active_shoe_mask |= Bit(side);
    }
    // range check of a new sample; a good one replaces the held sample
    bool range_bad = false;
    const bool sample = sh.fresh && !sh.comm_error && sh.age_us <= p.shoe_timeout_us;
    if (sample) {
      for (int pad = 0; pad < kPadsPerShoe; ++pad) {
        const float f = sh.frf_N[pad];
        if (!Finite(f) || f < p.frf_pad_min_N || f >= p.frf_pad_max_N) range_bad = true;
      }
      if (!Finite(sh.airbag_kg) || sh.airbag_kg < -5.0F || sh.airbag_kg > 2.0F * p.total_mass_kg) {
        range_bad = true;
      }
      if (!range_bad) {
        for (int pad = 0; pad < kPadsPerShoe; ++pad) {
          ss.frf_N[pad] = sh.frf_N[pad] > 0.0F ? sh.frf_N[pad] : 0.0F;
        }
        ss.airbag_kg = sh.airbag_kg;
        ss.has_sample = true;
      }
    }
    // the verdict of the last sample stands until the next one (500 Hz shoe, 1 kHz loop)
    if (ss.range.Update(sample, range_bad, dt_us, p.frf_range_debounce_us)) {
      d->active_bits |= kFaultFrfRange;
      d->active_shoe_mask |= Bit(side);
    }
    if (sh.age_us > p.shoe_timeout_us) {
      d->active_bits |= kFaultShoeTimeout;
      d->active_shoe_mask |= Bit(side);
      ss.has_sample = false;
      ss.range.Forget();
    }
    // the pads' sum, through the air bag's own lag, against this sole's air bag
    const float sum = ss.frf_N[kToe] + ss.frf_N[kBall] + ss.frf_N[kHeel];
    if (!ss.has_sample) {
      ss.frf_sum_lag_primed = false;
    } else if (!ss.frf_sum_lag_primed) {
      ss.frf_sum_lagged_N = sum;
      ss.frf_sum_lag_primed = true;
    } else {
      ss.frf_sum_lagged_N += LowPassAlpha(static_cast<float>(dt_us) * kUsToS,
                                          p.airbag_time_constant_s) *
                             (sum - ss.frf_sum_lagged_N);
    }
    const bool mismatch = p.airbag_check && ss.has_sample &&
                          Abs(ss.frf_sum_lagged_N - ss.airbag_kg * p.gravity_mps2) >
                              p.frf_airbag_tolerance_fraction * weight_N;
    if (ss.airbag_mismatch.Update(mismatch, dt_us, p.frf_plausibility_debounce_us)) {
      d->active_bits |= kFaultFrfPlausibility;
      d->active_shoe_mask |= Bit(side);
    }
    for (int pad = 0; pad < kPadsPerShoe; ++pad) frf[side * kPadsPerShoe + pad] = ss.frf_N[pad];
  }
  // COP (11)-(12) and F; more weight on the feet than the whole man is implausible
  d->cop = ComputeCop(frf, p.pad_x_m, p.cop_min_load_N);
  if (s->supervisor.frf_total.Update(d->cop.total_N > p.frf_total_max_fraction * weight_N, dt_us,
                                     p.frf_plausibility_debounce_us)) {
    d->active_bits |= kFaultFrfPlausibility;
  }
  const bool shoes_ok = s->shoe[kLeft].has_sample && s->shoe[kRight].has_sample &&
                        d->active_shoe_mask == 0 && s->supervisor.shoe_fault_mask == 0;
  d->cop_ok = shoes_ok && d->cop.valid;
}

void ProcessAccel(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d) {
  const AccelInput& a = in.accel;
  SupervisorState& sup = s->supervisor;
  // rejected frames over the accelerometer's last frames (every second period)
  if (sup.accel_comm.Update(a.fresh || a.comm_error, a.comm_error, p.comm_error_window_frames,
                            p.comm_error_limit)) {
    d->active_bits |= kFaultCommIntegrity;
  }
  bool fresh_ok = false;
  bool magnitude_bad = false;
  const bool sample = a.fresh && !a.comm_error && a.age_us <= p.accel_timeout_us;
  if (sample) {
    const auto& f = a.specific_force_mps2;
    if (Finite(f[0]) && Finite(f[1]) && Finite(f[2])) {
      s->accel_norm_mps2 = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
      s->accel_pitch_rad = AccelPitch(f);
      s->has_accel = true;
      fresh_ok = true;
    } else {
      magnitude_bad = true;
    }
  }
  // |f| far from g (or not finite) for longer than any transfer acceleration lasts, judged
  // per sample; the verdict of the last sample stands until the next one
  if (fresh_ok && Abs(s->accel_norm_mps2 - p.gravity_mps2) > p.accel_magnitude_tolerance_mps2) {
    magnitude_bad = true;
  }
  if (a.age_us > p.accel_timeout_us) {
    d->active_bits |= kFaultAccelTimeout;
    s->has_accel = false;
    sup.accel_magnitude.Forget();
  }
  if (sup.accel_magnitude.Update(sample, magnitude_bad, dt_us, p.accel_magnitude_debounce_us)) {
    d->active_bits |= kFaultAccelMagnitude;
  }
  // pot chain trunk angle (foot flat), mean of the legs
  float sum = 0.0F;
  for (int side = 0; side < kNumSides; ++side) sum += PotChainRad(d->angle_rad, side);
  d->pots_trunk_rad = 0.5F * sum;
  const bool pots_ok = d->angle_ok[0] && d->angle_ok[1] && d->angle_ok[2] && d->angle_ok[3] &&
                       d->angle_ok[4] && d->angle_ok[5];
  // the bias learns only while he sits or stands (not from the transfers' accelerations)
  const bool still = s->phase == Phase::kSitting || s->phase == Phase::kStanding;
  s->trunk.Update(d->pots_trunk_rad, s->accel_pitch_rad, s->accel_norm_mps2,
                  fresh_ok && pots_ok, still, static_cast<float>(dt_us) * kUsToS, p);
  // the accelerometer and the pots disagree about the trunk for a long time (judged once
  // the filter is aligned), or they could not be aligned at all while he sat or stood
  const bool inconsistent =
      s->trunk.primed && pots_ok && Abs(s->trunk.bias_rad) > p.trunk_consistency_max_rad;
  if (sup.trunk_consistency.Update(inconsistent, dt_us, p.trunk_consistency_debounce_us) ||
      s->trunk.AlignmentOverdue(p)) {
    d->active_bits |= kFaultTrunkConsistency;
  }
}

// --- supervisor ------------------------------------------------------------------------

/// A runaway's unit pushes its joint with at least this fraction of its rating (a unit
/// that is off, or only holding, does not run away).
constexpr float kRunawayMinTorqueFraction = 0.1F;

void CheckActuators(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d) {
  for (int j = 0; j < kNumJoints; ++j) {
    const PowerUnitInput& u = in.power_unit[j];
    JointState& js = s->joint[j];
    const float rating = kPowerUnitRatingNm[j % kJointsPerLeg];
    const bool sample = u.fresh && !u.comm_error;
    // the unit's own report
    if (sample && u.status.fault_code != 0) {
      d->active_bits |= kFaultUnitReported;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    // per-sample verdicts stand until the next sample (a lost frame neither restarts nor
    // skips a debounce); a unit past its timeout is the timeout fault's
    if (u.age_us > p.unit_timeout_us) {
      js.unit_disabled.Forget();
      js.torque_mismatch.Forget();
      js.overcurrent.Forget();
    }
    const bool lost_enable = s->last_enable[j] && !u.status.enabled;
    if (js.unit_disabled.Update(sample, lost_enable, dt_us, p.unit_disabled_debounce_us)) {
      d->active_bits |= kFaultUnitReported;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    // measured torque vs what was commanded last period (0 when disabled)
    const bool finite = Finite(u.current_A);
    if (sample && !finite) {
      d->active_bits |= kFaultUnitReported;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    const bool judged = sample && finite;
    const float measured = judged ? u.current_A * p.torque_per_current_Nm_per_A[j] : 0.0F;
    const float expected = s->last_enable[j] ? s->last_cmd_Nm[j] : 0.0F;
    const bool mismatch = Abs(measured - expected) > p.torque_tracking_fraction * rating;
    if (js.torque_mismatch.Update(judged, mismatch, dt_us, p.torque_tracking_debounce_us)) {
      d->active_bits |= kFaultTorqueTracking;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    // runaway: faster than any transfer needs; with runaway_needs_unit_torque, only with the
    // unit's own torque behind the motion (at least 10 % of its rating) and not its
    // command's: the command pushes the other way or is 0, or the current disagrees with
    // it. A joint moved fast against its unit's torque is moved from outside (a spasm, W2),
    // and one moved by the torque the unit was told to make is the control law's (a PD's
    // rebound after a spasm's push): switching that unit off dropped a standing man onto
    // the chair at 2.2 m/s (W2 +30 N m, phases campaign). A unit that really ignores its
    // command is also bit 6 within 20 ms.
    const float speed = d->speed_rad_s[j];
    const bool unit_drives =
        judged && measured * speed > 0.0F && Abs(measured) > kRunawayMinTorqueFraction * rating;
    const bool not_commanded = mismatch || expected * speed <= 0.0F;
    const bool fast = d->own_angle[j] && Abs(speed) > p.joint_speed_limit_rad_s &&
                      (!p.runaway_needs_unit_torque || (unit_drives && not_commanded));
    if (js.over_speed.Update(fast, dt_us, p.speed_debounce_us)) {
      d->active_bits |= kFaultJointSpeed;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    const bool over = Abs(measured) > p.overcurrent_fraction * rating;
    if (js.overcurrent.Update(judged, over, dt_us, p.overcurrent_debounce_us)) {
      d->active_bits |= kFaultOvercurrent;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
  }
}

void CheckMotion(const Params& p, uint32_t dt_us, State* s, Derived* d) {
  SupervisorState& sup = s->supervisor;
  const bool transfer = s->phase == Phase::kSitToStand || s->phase == Phase::kStandToSit;
  const bool on_feet = transfer || s->phase == Phase::kStanding;
  // left vs right hip and knee while the legs carry him
  for (int type = 0; type < 2; ++type) {
    const int l = JointIndex(kLeft, type);
    const int r = JointIndex(kRight, type);
    const bool both = d->own_angle[l] && d->own_angle[r];
    const bool apart = on_feet && both && Abs(d->angle_rad[l] - d->angle_rad[r]) > p.asymmetry_max_rad;
    if (sup.asymmetry[type].Update(apart, dt_us, p.asymmetry_debounce_us)) {
      d->active_bits |= kFaultAsymmetry;
    }
  }
  // left vs right pot chain: both feet flat (each loaded) under one pelvis, ankle - knee +
  // hip is the trunk angle on either side. A pot the control loop follows hides its error
  // from the same joint of the other leg (the loop moves the real joint instead), not from
  // the chain: the real body still closes it, so the difference is the pot's error itself
  bool own_all = true;
  for (int j = 0; j < kNumJoints; ++j) own_all = own_all && d->own_angle[j];
  const float min_foot_N = p.chain_min_foot_load_N_per_kg * p.total_mass_kg;
  const bool flat = ShoesHealthy(*d, *s) && d->cop.foot_load_N[kLeft] >= min_foot_N &&
                    d->cop.foot_load_N[kRight] >= min_foot_N;
  std::array<float, kNumSides> chain_rad{};
  for (int side = 0; side < kNumSides; ++side) chain_rad[side] = PotChainRad(d->angle_rad, side);
  const bool broken = on_feet && own_all && flat &&
                      Abs(chain_rad[kLeft] - chain_rad[kRight]) > p.chain_consistency_max_rad;
  if (sup.chain_consistency.Update(broken, dt_us, p.chain_consistency_debounce_us)) {
    d->active_bits |= kFaultChainConsistency;
  }
  // the joints follow their references during the transfers (locked joint, weak unit)
  for (int side = 0; side < kNumSides; ++side) {
    const int h = JointIndex(side, kHip);
    const int k = JointIndex(side, kKnee);
    const bool hip_off = transfer && !s->hold &&
                         Abs(s->hip_ref_rad[side] - d->angle_rad[h]) > p.tracking_error_max_rad;
    const bool knee_off = transfer && !s->hold &&
                          Abs(s->knee_ref_rad[side] - d->angle_rad[k]) > p.tracking_error_max_rad;
    if (s->joint[h].tracking.Update(hip_off, dt_us, p.tracking_error_debounce_us) ||
        s->joint[k].tracking.Update(knee_off, dt_us, p.tracking_error_debounce_us)) {
      d->active_bits |= kFaultTrackingError;
    }
  }
  // a transfer far longer than planned (not while a protective stop has stopped it)
  if (transfer && !s->hold) {
    const float planned_us = s->knee_plan[kLeft].duration_s * 1.0e6F;
    if (static_cast<float>(s->time_in_phase_us) >
        planned_us + static_cast<float>(p.transfer_timeout_margin_us)) {
      d->active_bits |= kFaultTransferTimeout;
    }
  }
  // descending past the seat: the chair is not where it was
  if (s->phase == Phase::kStandToSit || s->phase == Phase::kSeating) {
    for (int side = 0; side < kNumSides; ++side) {
      const float target = s->knee_plan[side].end_rad;
      if (d->angle_rad[JointIndex(side, kKnee)] > target + p.descent_overrun_rad) {
        d->active_bits |= kFaultDescentOverrun;
      }
    }
  }
  // no seat where it should be (W5): the seat search has gone its whole way and waited, or the
  // hip is seat_search_depth_m below the seat's height, and the feet still carry him
  if (s->phase == Phase::kStandToSit && s->seat_search && !s->hold) {
    bool at_end = true;
    for (int side = 0; side < kNumSides; ++side) {
      at_end = at_end && s->knee_ref_rad[side] >= s->knee_plan[side].end_rad +
                                                      p.seat_search_knee_extra_rad - 1.0e-3F;
    }
    if (ShoesHealthy(*d, *s) && d->cop.total_N > s->seat_frf_max_N) {
      s->seat_frf_max_N = d->cop.total_N;
    }
    const bool carried = SeatCarries(p, *d, *s, s->seat_frf_max_N);
    const bool too_low = s->rise_seen && HipHeight(p, d->angle_rad) <
                                             s->hip_height_at_rise_start_m - p.seat_search_depth_m;
    if (s->seat_search_end.Update(at_end && !carried, dt_us, p.seat_search_wait_us) ||
        (too_low && !carried)) {
      d->active_bits |= kFaultDescentOverrun;
    }
  }
  // start-up self-test: seated (or standing, when switched on standing), every pot inside
  // that posture's window
  sup.since_init_us += dt_us;
  if (!sup.self_test_done && sup.since_init_us >= p.self_test_us) {
    sup.self_test_done = true;
    const auto& lo = p.start_standing ? p.standing_min_rad : p.seated_min_rad;
    const auto& hi = p.start_standing ? p.standing_max_rad : p.seated_max_rad;
    bool in_window = true;
    for (int j = 0; j < kNumJoints; ++j) {
      const int type = j % kJointsPerLeg;
      in_window = in_window && d->own_angle[j] && d->angle_rad[j] >= lo[type] &&
                  d->angle_rad[j] <= hi[type];
    }
    if (!in_window) d->active_bits |= kFaultSelfTest;
  }
}

ReactionPlan PlanReaction(const Params& p, const State& s, const Derived& d) {
  ReactionPlan r;
  const SupervisorState& sup = s.supervisor;
  const uint32_t bits = sup.fault_bits;
  if (bits == 0) return r;
  r.inhibit_start = true;
  r.reaction = Reaction::kInhibitStart;
  // a joint whose unit misbehaves is switched off; a lost pot with no substitute too
  uint8_t off = sup.unit_fault_mask;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!d.angle_ok[j]) off |= Bit(j);
  }
  r.joint_off_mask = off;
  switch (s.phase) {
    case Phase::kSitting:
      // seated: passive is safe; nothing may start
      r.torque_off = true;
      r.reaction = Reaction::kTorqueOff;
      break;
    case Phase::kSitToStand:
    case Phase::kStanding:
    case Phase::kStandToSit:
      // on his feet: never drop him; hold unless the fault only concerns starting
      if ((bits & ~kStartOnlyFaults) != 0) {
        r.hold = true;
        r.reaction = Reaction::kHold;
        // half-way up or down a frozen posture is not one he can keep (his arms let go, a
        // unit is off): the stop lowers him onto the seat along the transfer's own plan,
        // unless the seat is not where it was (then it only holds)
        r.lower = (s.phase == Phase::kSitToStand ? p.stop_lowers_rise
                                                 : s.phase == Phase::kStandToSit &&
                                                       p.stop_lowers_descent) &&
                  (bits & kFaultDescentOverrun) == 0;
        if (r.lower) r.reaction = Reaction::kLower;
      }
      break;
    case Phase::kSeating:
      // the decay is itself the safe stop; only a missing chair stops it
      if ((bits & kSeatingHoldFaults) != 0) {
        r.hold = true;
        r.reaction = Reaction::kHold;
      }
      break;
  }
  return r;
}

// --- protective stop in phases 1 and 3: lowering him onto the seat ----------------------

/// Under a stop that lowers him in the descent, moves the descent plan's clock on (the
/// descent continued): at most at the plan's own speed, and slower where the plan's hip
/// height (l1 + l2 cos knee, shank upright, the profile the plan is made in) would sink
/// faster than stop_lowering_speed_mps.
void AdvanceStopPlan(const Params& p, uint32_t dt_us, State* s) {
  const float t_s = static_cast<float>(s->plan_time_us) * kUsToS;
  float height_speed_mps = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const KneeSample k = SampleKneeTrajectory(s->knee_plan[side], t_s);
    const float v = p.thigh_length_m * Abs(std::sin(k.angle_rad) * k.speed_rad_s);
    if (v > height_speed_mps) height_speed_mps = v;
  }
  const float rate =
      height_speed_mps > p.stop_lowering_speed_mps ? p.stop_lowering_speed_mps / height_speed_mps
                                                   : 1.0F;
  const auto step = static_cast<uint32_t>(std::lround(rate * static_cast<float>(dt_us)));
  if (s->plan_time_us < 0xF0000000U) s->plan_time_us += step;
}

/// A stop that lowers him during the rise begins: the knees are planned from where they are
/// back to the angle the rise began from (PlanKneeTrajectory, the rise's own min-jerk in
/// hip height, l1 + l2 cos knee), over the time that keeps the hip height's peak speed
/// (1.875 x its change / duration for that profile) at stop_lowering_speed_mps, at least
/// 1 s; the hips go back to the angle the rise began from along the same profile, the
/// shanks hold the angle they had at the stop (the ankle on the descent's position loop):
/// the thighs and the trunk return to the seated posture he rose from, starting from the
/// measured one (no pull towards a plan he is ahead of).
void BeginStopLoweringRise(const Params& p, const Derived& d, State* s) {
  SupervisorState& sup = s->supervisor;
  float dh_m = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const float from = d.angle_rad[JointIndex(side, kKnee)];
    const float to = s->knee_at_rise_start_rad[side];
    const float dh = p.thigh_length_m * Abs(std::cos(to) - std::cos(from));
    if (dh > dh_m) dh_m = dh;
  }
  float period_s = 1.875F * dh_m / p.stop_lowering_speed_mps;
  if (period_s < 1.0F) period_s = 1.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const float from = d.angle_rad[JointIndex(side, kKnee)];
    sup.stop_knee_plan[side] = PlanKneeTrajectory(from, s->knee_at_rise_start_rad[side],
                                                  period_s, p.knee_ref_speed_max_rad_s);
    sup.stop_hip_from_rad[side] = d.angle_rad[JointIndex(side, kHip)];
    sup.stop_ankle_from_rad[side] = d.angle_rad[JointIndex(side, kAnkle)];
    s->ankle_ref_rad[side] = sup.stop_ankle_from_rad[side];
    s->knee_ref_rad[side] = from;
    s->hip_ref_rad[side] = sup.stop_hip_from_rad[side];
  }
  sup.stop_time_us = 0;
  sup.stop_near_seat =
      HipHeight(p, d.angle_rad) < s->hip_height_at_rise_start_m + p.seat_height_margin_m;
}

/// The references of a stop lowering him during the rise, one period on.
void UpdateStopLoweringRise(uint32_t dt_us, State* s) {
  SupervisorState& sup = s->supervisor;
  if (sup.stop_time_us < 0xF0000000U) sup.stop_time_us += dt_us;
  const float t_s = static_cast<float>(sup.stop_time_us) * kUsToS;
  for (int side = 0; side < kNumSides; ++side) {
    const KneeTrajectory& plan = sup.stop_knee_plan[side];
    const KneeSample k = SampleKneeTrajectory(plan, t_s);
    s->knee_ref_rad[side] = k.angle_rad;
    s->knee_ref_speed_rad_s[side] = k.speed_rad_s;
    const float u = Clamp(t_s / plan.duration_s, 0.0F, 1.0F);
    s->hip_ref_rad[side] =
        sup.stop_hip_from_rad[side] +
        (s->hip_at_rise_start_rad[side] - sup.stop_hip_from_rad[side]) * CogHeightProfile(u);
    s->ankle_ref_rad[side] = sup.stop_ankle_from_rad[side];
    s->hip_ref_saturated[side] = false;
  }
}

/// Lowering under a stop: once the plan has brought the references down to the seat (the
/// rise taken back to its start posture, the descent to its end), the seat reached as the descent
/// judges it, (6) the mean knee within seat_knee_margin_rad of the seated angle (rising:
/// the one he rose from) or (6') the hip back within seat_height_margin_m of its height at
/// the rise start, for seat_debounce_us; then the torques decay to the
/// seated output over seat_decay_us (the landing of phase 4) and stay there: the knee
/// units cancel the spring, his legs are free. No phase transition is taken.
void UpdateStopSettle(const Params& p, const Derived& d, uint32_t dt_us, State* s) {
  SupervisorState& sup = s->supervisor;
  if (ShoesHealthy(d, *s) && d.cop.total_N > sup.stop_frf_max_N) sup.stop_frf_max_N = d.cop.total_N;
  const bool plan_done = s->phase == Phase::kSitToStand
                             ? static_cast<float>(sup.stop_time_us) * kUsToS >=
                                   sup.stop_knee_plan[kLeft].duration_s
                             : static_cast<float>(s->plan_time_us) * kUsToS >=
                                   s->knee_plan[kLeft].duration_s;
  const float seat_knee =
      s->phase == Phase::kSitToStand
          ? 0.5F * (s->knee_at_rise_start_rad[kLeft] + s->knee_at_rise_start_rad[kRight])
          : 0.5F * (s->knee_plan[kLeft].end_rad + s->knee_plan[kRight].end_rad);
  const float knee = 0.5F * (d.angle_rad[JointIndex(kLeft, kKnee)] +
                             d.angle_rad[JointIndex(kRight, kKnee)]);
  const bool low =
      HipHeight(p, d.angle_rad) < s->hip_height_at_rise_start_m + p.seat_height_margin_m;
  // (and, as phase 4, only once the seat carries him: the feet unloaded)
  if (!sup.stop_settling &&
      sup.stop_seat.Update(
          plan_done && (knee > seat_knee - p.seat_knee_margin_rad || low) &&
              (!p.seat_evidence_required || SeatCarries(p, d, *s, sup.stop_frf_max_N)),
          dt_us, p.seat_debounce_us)) {
    sup.stop_settling = true;
    sup.stop_settle_us = 0;
  }
  if (sup.stop_settling && !sup.stop_down) {
    sup.stop_settle_us += dt_us;
    if (sup.stop_settle_us >= p.seat_decay_us) sup.stop_down = true;
  }
}

/// The weight of the control law against the seated output while a stop settles him on the
/// seat: 1 before, a raised cosine to 0 over seat_decay_us (as phase 4), 0 once down.
float StopSettleWeight(const Params& p, const SupervisorState& sup) {
  if (!sup.stop_settling) return 1.0F;
  const float u = Clamp(static_cast<float>(sup.stop_settle_us) /
                            static_cast<float>(p.seat_decay_us), 0.0F, 1.0F);
  return 0.5F * (1.0F + std::cos(kPi * u));
}

/// Forgets a stop's lowering (a hold that ended by a manual restart).
void ResetStopLowering(SupervisorState* sup) {
  sup->stop_lowering = false;
  sup->stop_time_us = 0;
  sup->stop_seat.held_us = 0;
  sup->stop_frf_max_N = 0.0F;
  sup->stop_settling = false;
  sup->stop_settle_us = 0;
  sup->stop_down = false;
}

// --- references and phase machine --------------------------------------------------------

void PlanDescent(const Params& p, const Derived& d, State* s) {
  for (int side = 0; side < kNumSides; ++side) {
    const float from = d.angle_rad[JointIndex(side, kKnee)];
    const float to = Clamp(s->knee_at_rise_start_rad[side] + p.descent_knee_extra_rad,
                           p.stand_knee_rad, p.joint_max_rad[kKnee] - p.ref_rom_margin_rad);
    s->knee_plan[side] = PlanKneeTrajectory(s->knee_ref_rad[side] < from ? from : s->knee_ref_rad[side],
                                            to, p.descent_period_s, p.knee_ref_speed_max_rad_s);
    // the shank's plan: from where it stands to the seat's (the first rise's: the feet
    // have not moved) + descent_ankle_extra_rad, inside the ROM margin
    const float ankle = d.angle_rad[JointIndex(side, kAnkle)];
    s->ankle_plan_start_rad[side] = ankle;
    s->ankle_ref_rad[side] = ankle;
    s->ankle_plan_end_rad[side] = Clamp(
        (s->rise_seen ? s->ankle_at_rise_start_rad[side] : p.descent_ankle_end_default_rad) +
            p.descent_ankle_extra_rad,
        p.joint_min_rad[kAnkle] + p.ref_rom_margin_rad,
        p.joint_max_rad[kAnkle] - p.ref_rom_margin_rad);
  }
  // the lean-first stage begins (it ends at once when descent_lean_max_us is 0)
  s->descent_lean_done = false;
}

/// The model CoM (13) of the current posture (mean of the legs), from the ankle axis, m.
float MeanModelCom(const Params& p, const Derived& d) {
  LegAngles q;
  q.hip_rad = 0.5F * (d.angle_rad[JointIndex(kLeft, kHip)] + d.angle_rad[JointIndex(kRight, kHip)]);
  q.knee_rad =
      0.5F * (d.angle_rad[JointIndex(kLeft, kKnee)] + d.angle_rad[JointIndex(kRight, kKnee)]);
  q.ankle_rad =
      0.5F * (d.angle_rad[JointIndex(kLeft, kAnkle)] + d.angle_rad[JointIndex(kRight, kAnkle)]);
  return ModelCop(WholeBodyModel(p), q);
}

/// The COP reference a transfer starts from: the model CoM of the current posture, kept 3 cm
/// inside the heels and at most the reference.
float BumplessCopStart(const Params& p, const Derived& d) {
  const float heel = p.pad_x_m[kHeel] > p.pad_x_m[kPadsPerShoe + kHeel]
                         ? p.pad_x_m[kHeel]
                         : p.pad_x_m[kPadsPerShoe + kHeel];
  return Clamp(MeanModelCom(p, d), heel + 0.03F, p.cop_ref_m);
}

void EnterPhase(const Params& p, Phase next, const Derived& d, State* s) {
  s->phase = next;
  s->time_in_phase_us = 0;
  s->standing.held_us = 0;
  s->sit.held_us = 0;
  s->seat.held_us = 0;
  s->seat_near.held_us = 0;
  s->seat_search = false;
  s->seat_search_end.held_us = 0;
  s->start.held_us = 0;
  switch (next) {
    case Phase::kSitting:
      s->armed = false;
      s->rearm.held_us = 0;
      s->decay = 1.0F;
      break;
    case Phase::kSitToStand:
      // plan the rise from where the knees are; references start at the measured posture
      s->plan_time_us = 0;
      for (int side = 0; side < kNumSides; ++side) {
        const float knee = d.angle_rad[JointIndex(side, kKnee)];
        // the seat the descents return to: the posture of the first rise after start-up
        // (he sat where he chose); later rises start where the suit's own descent put him,
        // and aiming at that would add each landing's error to the next (the soak's drift)
        if (!s->rise_seen) {
          s->knee_at_rise_start_rad[side] = knee;
          s->ankle_at_rise_start_rad[side] = d.angle_rad[JointIndex(side, kAnkle)];
        }
        s->hip_at_rise_start_rad[side] = d.angle_rad[JointIndex(side, kHip)];
        s->knee_plan[side] =
            PlanKneeTrajectory(knee, p.stand_knee_ref_rad, p.rise_period_s,
                               p.knee_ref_speed_max_rad_s);
        s->knee_ref_rad[side] = knee;
        s->hip_ref_rad[side] = d.angle_rad[JointIndex(side, kHip)];
      }
      // bumpless COP reference: from the model CoM of the posture he chose (kept 3 cm
      // inside the heels, at most the reference) to the standing reference along the
      // rise's progress, so (7) starts at no error and (14) at his posture
      s->cop_ref_start_m = BumplessCopStart(p, d);
      s->cop_ref_m = s->cop_ref_start_m;
      if (!s->rise_seen) s->hip_height_at_rise_start_m = HipHeight(p, d.angle_rad);
      s->rise_seen = true;
      break;
    case Phase::kStanding:
      break;
    case Phase::kStandToSit:
      s->plan_time_us = 0;
      PlanDescent(p, d, s);
      // bumpless again: he has just pushed his COP back to ask; (14) starts from the
      // posture he stands in and returns to the reference along the descent's progress
      // (a step to the reference leans his trunk forward at full hip speed, and the
      // reaction on his legs tips the shanks back against the chair)
      s->cop_ref_start_m = BumplessCopStart(p, d);
      s->cop_ref_m = s->cop_ref_start_m;
      break;
    case Phase::kSeating:
      s->decay = 1.0F;
      break;
  }
}

void UpdateReferences(const Params& p, const Derived& d, uint32_t dt_us, State* s) {
  const float dt_s = static_cast<float>(dt_us) * kUsToS;
  const float t_s = static_cast<float>(s->plan_time_us) * kUsToS;
  const LinkModel body = WholeBodyModel(p);
  // measured-COP trim of the (14) target while the feet carry him (not seated, not held)
  // (not during the rise: the COP of an accelerating body is not its CoM)
  const bool on_feet = d.cop_ok &&
                       (s->phase == Phase::kStanding || s->phase == Phase::kStandToSit) &&
                       d.cop.total_N >= p.cop_trim_min_load_fraction * p.total_mass_kg *
                                            p.gravity_mps2;
  if (on_feet) {
    const float gain = s->phase == Phase::kStandToSit ? p.cop_trim_descent_gain_per_s
                                                      : p.cop_trim_gain_per_s;
    s->cop_trim_m = Clamp(s->cop_trim_m + gain *
                                              (s->cop_ref_m - d.cop.x_cop_m) * dt_s,
                          -p.cop_trim_max_m, p.cop_trim_max_m);
  } else if (s->phase == Phase::kSitting || s->phase == Phase::kSitToStand) {
    s->cop_trim_m = 0.0F;
  }
  // descent, lean first: the knees wait (the plan's clock stands) until the trunk has
  // brought the model CoM to within descent_lean_margin_m of the reference, for at most
  // descent_lean_max_us. Bending the knees with the CoM over the ankles tips the shanks back
  // (the heel-limited ankles cannot push the body forward), so the CoM goes first.
  // While it waits, the COP reference of (14) moves from where he stood towards the
  // reference at descent_lean_cop_speed_mps, so the trunk leans the CoM forward; the knee
  // plan then starts from there.
  if (s->phase == Phase::kStandToSit && !s->descent_lean_done) {
    if (s->time_in_phase_us >= p.descent_lean_max_us ||
        MeanModelCom(p, d) >= p.cop_ref_m - p.descent_lean_margin_m) {
      s->descent_lean_done = true;
      s->cop_ref_start_m = s->cop_ref_m;
    } else {
      s->plan_time_us = s->plan_time_us > dt_us ? s->plan_time_us - dt_us : 0;
      s->cop_ref_m = Slew(s->cop_ref_m, p.cop_ref_m, p.descent_lean_cop_speed_mps * dt_s);
    }
  }
  // phases 1 and 3: the COP reference moves with the transfer's progress (the knee plan's
  // profile) from where it started to the reference
  if (s->phase == Phase::kSitToStand ||
      (s->phase == Phase::kStandToSit && s->descent_lean_done)) {
    const float u = t_s / s->knee_plan[kLeft].duration_s;
    s->cop_ref_m = s->cop_ref_start_m + (p.cop_ref_m - s->cop_ref_start_m) * CogHeightProfile(u);
  }
  for (int side = 0; side < kNumSides; ++side) {
    // knee: the planned trajectory of phases 1 and 3, the standing angle in phase 2
    float knee_target = s->knee_ref_rad[side];
    float knee_speed = 0.0F;
    // phases 2 and 4 finish the plan of phases 1 and 3 (it ends at the standing / seated
    // angle), so the reference is continuous across the transitions
    switch (s->phase) {
      case Phase::kSitToStand:
      case Phase::kStanding:
      case Phase::kStandToSit:
      case Phase::kSeating: {
        const KneeSample k = SampleKneeTrajectory(s->knee_plan[side], t_s);
        knee_target = k.angle_rad;
        knee_speed = k.speed_rad_s;
        // the seat search: past the plan, on at seat_search_knee_speed_rad_s, to at most
        // seat_search_knee_extra_rad beyond its end, until the seat carries him
        // (not under a stop: a stop that lowers him ends at the plan's end)
        if (s->phase == Phase::kStandToSit && s->seat_search && !s->hold) {
          const float limit = s->knee_plan[side].end_rad + p.seat_search_knee_extra_rad;
          const float search = s->knee_ref_rad[side] + p.seat_search_knee_speed_rad_s * dt_s;
          if (search > knee_target) {
            knee_target = search < limit ? search : limit;
            knee_speed = search < limit ? p.seat_search_knee_speed_rad_s : 0.0F;
          }
        }
        // landing: never back up from where the search found the seat
        if (s->phase == Phase::kSeating && s->knee_ref_rad[side] > knee_target) {
          knee_target = s->knee_ref_rad[side];
          knee_speed = 0.0F;
        }
        break;
      }
      case Phase::kSitting:
        knee_target = d.angle_rad[JointIndex(side, kKnee)];
        break;
    }
    // backstop rate limit (the plan already respects it)
    const float step = 1.1F * p.knee_ref_speed_max_rad_s * dt_s;
    s->knee_ref_rad[side] = s->phase == Phase::kSitting
                                ? knee_target
                                : Slew(s->knee_ref_rad[side], knee_target, step);
    s->knee_ref_speed_rad_s[side] = knee_speed;
    // descent: the shank's planned angle along the knee plan's progress
    if (s->phase == Phase::kStandToSit) {
      const float u = t_s / s->knee_plan[side].duration_s;
      s->ankle_ref_rad[side] =
          s->ankle_plan_start_rad[side] +
          (s->ankle_plan_end_rad[side] - s->ankle_plan_start_rad[side]) * CogHeightProfile(u);
    }
    // hip: (14) for the COP reference, from this leg's ankle and knee, slewed
    const int h = JointIndex(side, kHip);
    if (s->phase == Phase::kSitting) {
      s->hip_ref_rad[side] = d.angle_rad[h];
      s->hip_ref_saturated[side] = false;
    } else if (s->phase == Phase::kSeating) {
      // landing: the seat takes his weight, the trunk stays where the descent left it
      s->hip_ref_saturated[side] = false;
    } else {
      const int a = JointIndex(side, kAnkle);
      const int k = JointIndex(side, kKnee);
      const HipFromCop hip = HipForCop(body, d.angle_rad[a], d.angle_rad[k],
                                       s->cop_ref_m + s->cop_trim_m, p.trunk_ref_min_rad,
                                       s->phase == Phase::kStanding ? p.stand_trunk_ref_max_rad
                                                                    : p.trunk_ref_max_rad);
      float target = Clamp(hip.hip_rad, p.joint_min_rad[kHip] + 0.05F, p.hip_ref_max_rad);
      // rising: never flex the hip beyond what he chose at the start. While the chair
      // still carries him a hip flexion torque lifts his light legs off the floor instead
      // of tipping his heavy trunk forward; the lean is his (arms), the suit keeps it
      if (s->phase == Phase::kSitToStand && target > s->hip_at_rise_start_rad[side]) {
        target = s->hip_at_rise_start_rad[side];
      }
      s->hip_ref_saturated[side] = hip.saturated || target != hip.hip_rad;
      // (descent: the limit is on the trunk's lean rate; the hip also follows the knee plan,
      // which turns the thigh under a trunk that keeps its angle)
      const float hip_speed = s->phase == Phase::kStandToSit
                                  ? p.descent_hip_ref_speed_max_rad_s + Abs(knee_speed)
                                  : p.hip_ref_speed_max_rad_s;
      s->hip_ref_rad[side] = Slew(s->hip_ref_rad[side], target, hip_speed * dt_s);
    }
  }
}

PhaseConditions EvaluateConditions(const Params& p, const Derived& d, const ReactionPlan& r,
                                   uint32_t dt_us, State* s, uint8_t* start_bits) {
  PhaseConditions c;
  c.hold = r.hold;
  // (1)-(3) with the accelerometer lean as a cross-check of (1)
  const float hip_l = d.angle_rad[JointIndex(kLeft, kHip)];
  const float hip_r = d.angle_rad[JointIndex(kRight, kHip)];
  const bool c1 = hip_l > p.start_hip_rad && hip_r > p.start_hip_rad;
  const bool c2 = d.cop_ok && d.cop.x_cop_m > p.start_cop_m;
  const float f_per_kg = d.cop.total_N / p.total_mass_kg;
  const bool c3 = d.cop_ok && f_per_kg > p.start_frf_N_per_kg;
  const bool c1b = s->trunk.primed && s->trunk.trunk_rad > p.start_trunk_rad;
  const bool all = c1 && c2 && c3 && c1b;
  // arming: in phase 0 the start conditions must first be absent for a while
  if (s->phase == Phase::kSitting && !s->armed && s->rearm.Update(!all, dt_us, p.rearm_us)) {
    s->armed = true;
  }
  *start_bits = static_cast<uint8_t>((c1 ? 1U : 0U) | (c2 ? 2U : 0U) | (c3 ? 4U : 0U) |
                                     (c1b ? 8U : 0U) | (s->armed ? 16U : 0U));
  const bool may_start = s->phase == Phase::kSitting && s->armed && !r.inhibit_start;
  c.start = s->start.Update(may_start && all, dt_us, p.start_debounce_us);
  // (4) both knees almost straight
  const float knee_l = d.angle_rad[JointIndex(kLeft, kKnee)];
  const float knee_r = d.angle_rad[JointIndex(kRight, kKnee)];
  const float knee_max = knee_l > knee_r ? knee_l : knee_r;
  c.standing = s->standing.Update(s->phase == Phase::kSitToStand && knee_max < p.stand_knee_rad,
                                  dt_us, p.stand_debounce_us);
  // (5) the COP leaves the reference region (after the standing posture settled)
  const bool out = d.cop_ok && (s->cop_ref_m - d.cop.x_cop_m > p.sit_cop_back_m ||
                                d.cop.x_cop_m - s->cop_ref_m > p.sit_cop_forth_m);
  const bool settled = s->time_in_phase_us >= p.stand_settle_us;
  // (a latched fault that only inhibits starts does not stop him from sitting down)
  c.sit_intent = s->sit.Update(s->phase == Phase::kStanding && settled && out, dt_us,
                               p.sit_debounce_us);
  // (6) the mean knee close to the seated angle of the rise start, or (6') the hip back
  // near the height it had then (a shank tilted back reaches the seat at a smaller knee):
  // where the seat should be; the seat search lowers him on from there (UpdateReferences).
  // The torques decay (phase 4) only once the seat carries him, the feet unloaded: without
  // a chair the posture alone is reached too (W5), and the search ends in a hold (bit 20)
  const bool descending = s->phase == Phase::kStandToSit;
  const bool near_seat = descending && NearSeat(p, d, *s);
  if (!p.seat_evidence_required) {
    // (the posture alone: the W5 hazard, docs/faults.md)
    c.seat_reached = s->seat.Update(near_seat, dt_us, p.seat_debounce_us);
  } else {
    if (!s->seat_search && s->seat_near.Update(near_seat, dt_us, p.seat_debounce_us)) {
      s->seat_search = true;
      s->seat_frf_max_N = d.cop.total_N;
    }
    c.seat_reached = s->seat.Update(
        near_seat && s->seat_search && SeatCarries(p, d, *s, s->seat_frf_max_N), dt_us,
        p.seat_debounce_us);
  }
  c.decay_done = s->phase == Phase::kSeating && s->time_in_phase_us >= p.seat_decay_us;
  return c;
}

// --- control law -----------------------------------------------------------------------

void LoadShare(const Params& p, const Derived& d, uint32_t dt_us, State* s) {
  float target = 0.5F;
  if (p.load_share_rule == LoadShareRule::kMeasured && d.cop_ok) {
    target = Clamp(d.cop.foot_load_N[kLeft] / d.cop.total_N, p.load_share_min,
                   1.0F - p.load_share_min);
  }
  const float alpha = LowPassAlpha(static_cast<float>(dt_us) * kUsToS, p.load_share_time_constant_s);
  s->load_share_left += alpha * (target - s->load_share_left);
}

// (7)-(9) with (15)-(17) and the knee spring, per leg, before limits.
void ControlLaw(const Params& p, const Derived& d, float dt_s, State* s,
                std::array<float, kNumJoints>* tau, std::array<float, kNumJoints>* gravity) {
  for (int side = 0; side < kNumSides; ++side) {
    const int h = JointIndex(side, kHip);
    const int k = JointIndex(side, kKnee);
    const int a = JointIndex(side, kAnkle);
    const float share = side == kLeft ? s->load_share_left : 1.0F - s->load_share_left;
    const LinkModel leg = LegModel(p, share);
    LegAngles q;
    q.hip_rad = d.angle_rad[h];
    q.knee_rad = d.angle_rad[k];
    q.ankle_rad = d.angle_rad[a];
    const GravityTorque g = GravityCompensation(leg, q, p.gravity_mps2);
    const float gc = p.gravity_compensation_fraction;
    const auto& gj = p.gravity_compensation_joint_fraction;
    (*gravity)[h] = gc * gj[kHip] * g.hip_Nm;
    (*gravity)[k] = gc * gj[kKnee] * g.knee_Nm;
    (*gravity)[a] = gc * gj[kAnkle] * g.ankle_Nm;
    // (8) hip
    (*tau)[h] = p.hip_kp_Nm_per_rad[side] * (s->hip_ref_rad[side] - q.hip_rad) -
                p.hip_kd_Nms_per_rad[side] * d.speed_rad_s[h] + (*gravity)[h];
    // standing: a bounded integral removes the knee's steady error (model mismatch); it
    // holds its value during a protective stop and is released in the descent
    const float knee_error = s->knee_ref_rad[side] - q.knee_rad;
    if (s->phase == Phase::kStanding && !s->hold) {
      s->knee_integral_Nm[side] = Clamp(s->knee_integral_Nm[side] +
                                            p.knee_ki_Nm_per_rad_s * knee_error * dt_s,
                                        -p.knee_integral_max_Nm, p.knee_integral_max_Nm);
    } else if (s->phase != Phase::kStanding && !s->hold) {
      s->knee_integral_Nm[side] = Slew(s->knee_integral_Nm[side], 0.0F, 10.0F * dt_s);
    }
    // (9) knee, minus the part the suit's spring already supplies
    (*tau)[k] = p.knee_kp_Nm_per_rad[side] * knee_error -
                p.knee_kd_Nms_per_rad[side] * d.speed_rad_s[k] + (*gravity)[k] -
                p.knee_spring_compensation_fraction * KneeSpringTorque(p, q.knee_rad) +
                s->knee_integral_Nm[side];
    // (7) ankle on the COP, or on its angle when the COP is lost.
    // Foot statics: a foot at rest carries its load F where the ankle torque puts it,
    // x_cop = -tau_ankle / F (tau dorsiflexion positive). Fed back through the measured
    // COP, (7) as printed (dtau/dx_cop = -KPa, and -KDa on its rate) is therefore a
    // positive feedback of loop gain KPa / F (1.8 standing at the default gains): the COP
    // runs to the heel or the toe within milliseconds. Quasi-statically the COP is the
    // ground projection of the CoM, so (7) regulates the CoM the model computes from the
    // joint angles (13) instead: a dorsiflexion torque pushes a CoM that is behind the
    // reference forward, the rate term damps it. The static part is what holds the links
    // above the foot with the load the foot actually carries (before seat-off the chair
    // takes most of it), -F_foot x_com; and the total never tips the foot.
    if (!s->ankle_angle_mode) {
      // (each foot's share of the measured load: the planar legs carry him side by side and
      // a per-foot term would let one ankle pull the load onto its own foot)
      const float load = 0.5F * d.cop.total_N;
      const float heel = p.pad_x_m[side * kPadsPerShoe + kHeel] + p.cop_limit_margin_m;
      const float toe = p.pad_x_m[side * kPadsPerShoe + kToe] - p.cop_limit_margin_m;
      const float x_com = d.com_x_m[side];
      // rising: a softer CoM law (the ankles pushing his CoM forward at their heel limit
      // while his arms pull him forward too carried him over his toes after seat-off)
      const float rise_gain = s->phase == Phase::kSitToStand ? p.rise_ankle_gain_fraction : 1.0F;
      (*gravity)[a] = -gc * gj[kAnkle] * load * Clamp(x_com, heel, toe);
      // in the descent the shank follows its planned angle (the hip places the CoM); so it
      // does while a stop lowers him during the rise, on the angle it had at the stop (the
      // rise's CoM law let his own pull on the bars pivot the shanks forward over his feet
      // once the knees stopped extending)
      const bool shank_plan = s->phase == Phase::kStandToSit ||
                              (s->phase == Phase::kSitToStand && s->supervisor.stop_lowering);
      const float ankle =
          shank_plan
              ? p.descent_ankle_kp_Nm_per_rad * (s->ankle_ref_rad[side] - q.ankle_rad) -
                    p.descent_ankle_kd_Nms_per_rad * d.speed_rad_s[a] + (*gravity)[a]
              : rise_gain * p.ankle_kp_Nm_per_m[side] * (s->cop_ref_m + s->cop_trim_m - x_com) -
                    p.ankle_kd_Nms_per_m[side] * d.com_speed_mps[side] + (*gravity)[a];
      (*tau)[a] = Clamp(ankle, -load * toe, -load * heel);
    } else {
      // no model weight on the ankle: feet merely unloaded (seated, no sensor fault), nothing
      // stands on it; or rising with the COP lost, where the model's whole weight about the
      // ankles is not what the feet carry (the seat and his arms take an unknown part): fed
      // forward it drove the shanks at 40 N m and tripped their runaway check (S6 mid-rise,
      // phases campaign)
      if ((s->supervisor.fault_bits & kCopFaults) == 0 || s->phase == Phase::kSitToStand) {
        (*gravity)[a] = 0.0F;
      }
      (*tau)[a] = p.ankle_hold_kp_Nm_per_rad * (s->ankle_hold_ref_rad[side] - q.ankle_rad) -
                  p.ankle_hold_kd_Nms_per_rad * d.speed_rad_s[a] + (*gravity)[a];
    }
  }
}

// Phase-0 output: the knee spring cancelled (legs free), everything else passive.
void SeatedTorque(const Params& p, const Derived& d, std::array<float, kNumJoints>* tau) {
  for (int j = 0; j < kNumJoints; ++j) (*tau)[j] = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const int k = JointIndex(side, kKnee);
    (*tau)[k] = -p.sit_spring_compensation_fraction * KneeSpringTorque(p, d.angle_rad[k]);
  }
}

}  // namespace

ParamCheck Init(const Params& params, State* state) {
  *state = State{};
  state->params_check = ValidateParams(params);
  state->initialised = true;
  state->cop_ref_m = params.cop_ref_m;
  if (state->params_check.status != ParamStatus::kOk) {
    state->supervisor.fault_bits |= kFaultParams;
  } else if (params.start_standing) {
    // switched on standing: phase 2 as after a rise from his chair's seated knee angle
    state->phase = Phase::kStanding;
    for (int side = 0; side < kNumSides; ++side) {
      state->knee_at_rise_start_rad[side] = params.start_standing_seat_knee_rad;
      state->knee_ref_rad[side] = params.stand_knee_ref_rad;
    }
  }
  return state->params_check;
}

Outputs Step(const Params& p, const Inputs& in, State* s) {
  Outputs out;
  Telemetry& tm = out.telemetry;
  SupervisorState& sup = s->supervisor;

  // parameters: an invalid set never enables anything
  s->params_check = ValidateParams(p);
  if (!s->initialised || s->params_check.status != ParamStatus::kOk) {
    sup.fault_bits |= kFaultParams;
    tm.fault_bits = sup.fault_bits;
    tm.reaction = Reaction::kTorqueOff;
    tm.params_invalid_field = s->params_check.field_number;
    s->last_cmd_Nm = out.torque_cmd_Nm;
    s->last_enable = out.enable;
    return out;
  }

  // period length from the time stamps; an overrun or a clock going back is a fault
  Derived d;
  uint32_t dt_us = p.control_period_us;
  if (s->have_last_t) {
    if (in.t_us <= s->last_t_us || in.t_us - s->last_t_us > p.deadline_max_us) {
      d.active_bits |= kFaultDeadline;
    }
    if (in.t_us > s->last_t_us) {
      const uint64_t gap = in.t_us - s->last_t_us;
      const uint64_t cap = 10ULL * p.control_period_us;
      dt_us = static_cast<uint32_t>(gap < cap ? gap : cap);
    }
  }
  s->last_t_us = in.t_us;
  s->have_last_t = true;
  s->time_in_phase_us += dt_us;
  if (!s->hold && s->plan_time_us < 0xF0000000U) s->plan_time_us += dt_us;

  // sensing and per-device checks
  ProcessJoints(p, in, dt_us, s, &d);
  ProcessShoes(p, in, dt_us, s, &d);
  ProcessAccel(p, in, dt_us, s, &d);
  CheckActuators(p, in, dt_us, s, &d);
  CheckMotion(p, dt_us, s, &d);
  if (in.estop) d.active_bits |= kFaultEstop;

  // latch; a manual restart clears only faults whose condition is gone
  const bool restart_edge = in.restart_request && !sup.restart_prev;
  sup.restart_prev = in.restart_request;
  if (restart_edge && sup.fault_bits != 0) {
    if (d.active_bits == 0 && d.active_joint_mask == 0 && d.active_unit_mask == 0 &&
        d.active_shoe_mask == 0) {
      const bool was_held = s->hold;
      const bool was_lowered = sup.stop_down;
      ResetStopLowering(&sup);
      sup.fault_bits = 0;
      sup.joint_fault_mask = 0;
      sup.unit_fault_mask = 0;
      sup.shoe_fault_mask = 0;
      sup.restart_refused = false;
      s->hold = false;
      // after a stop mid-transfer the way on is down, slowly, from where he is; a stop that
      // has already lowered him onto the seat leaves him seated
      if (was_lowered) {
        EnterPhase(p, Phase::kSitting, d, s);
      } else if (was_held &&
                 (s->phase == Phase::kSitToStand || s->phase == Phase::kStandToSit)) {
        EnterPhase(p, Phase::kStandToSit, d, s);
      }
      // seated: the start must re-arm (conditions absent for rearm_us) after a restart
      if (s->phase == Phase::kSitting) {
        s->armed = false;
        s->rearm.held_us = 0;
      }
    } else {
      sup.restart_refused = true;
    }
  }
  sup.fault_bits |= d.active_bits;
  sup.joint_fault_mask |= d.active_joint_mask;
  sup.unit_fault_mask |= d.active_unit_mask;
  sup.shoe_fault_mask |= d.active_shoe_mask;

  // reaction for this phase
  const ReactionPlan plan = PlanReaction(p, *s, d);
  const bool hold_begins = plan.hold && !s->hold;
  s->hold = plan.hold;
  sup.joint_off_mask = plan.joint_off_mask;
  if (plan.torque_off) sup.joint_off_mask = 0x3F;

  // the ankle law falls back to the angle when the COP is unusable; and while a stop lowers
  // him from just above the seat (within seat_height_margin_m of it) the shanks hold their
  // angle softly (ankle_hold gains): he sits back within a second, before his own pull on
  // the bars can pivot him over his feet against a stiff shank (phases campaign)
  const bool want_angle_mode = !d.cop_ok || (sup.fault_bits & kCopFaults) != 0 ||
                               (plan.lower && s->phase == Phase::kSitToStand &&
                                sup.stop_lowering && sup.stop_near_seat);
  if (want_angle_mode && !s->ankle_angle_mode) {
    s->ankle_hold_ref_rad[kLeft] = d.angle_rad[JointIndex(kLeft, kAnkle)];
    s->ankle_hold_ref_rad[kRight] = d.angle_rad[JointIndex(kRight, kAnkle)];
  }
  s->ankle_angle_mode = want_angle_mode;

  // phase machine
  uint8_t start_bits = 0;
  const PhaseConditions cond = EvaluateConditions(p, d, plan, dt_us, s, &start_bits);
  const Phase next = NextPhase(s->phase, cond);
  if (next != s->phase) EnterPhase(p, next, d, s);

  // references (frozen during a protective stop, or lowering him onto the seat)
  if (!s->hold) {
    UpdateReferences(p, d, dt_us, s);
  } else if (hold_begins) {
    for (int side = 0; side < kNumSides; ++side) s->knee_ref_speed_rad_s[side] = 0.0F;
  }
  if (s->hold && plan.lower) {
    if (s->phase == Phase::kSitToStand) {
      if (!sup.stop_lowering) BeginStopLoweringRise(p, d, s);
      UpdateStopLoweringRise(dt_us, s);
    } else {
      // (in the period the stop begins the plan's clock has already run its period)
      if (!hold_begins) AdvanceStopPlan(p, dt_us, s);
      UpdateReferences(p, d, dt_us, s);
    }
    sup.stop_lowering = true;
    UpdateStopSettle(p, d, dt_us, s);
  } else {
    ResetStopLowering(&sup);
  }
  if (s->phase == Phase::kSeating && !s->hold) {
    const float u = Clamp(static_cast<float>(s->time_in_phase_us) /
                              static_cast<float>(p.seat_decay_us), 0.0F, 1.0F);
    s->decay = 0.5F * (1.0F + std::cos(kPi * u));
  }

  // the model CoM (13) in each leg's posture and its rate, for (7)
  {
    const LinkModel body = WholeBodyModel(p);
    const float tau_s = TimeConstantFromCutoff(p.cop_speed_cutoff_Hz);
    for (int side = 0; side < kNumSides; ++side) {
      LegAngles q;
      q.hip_rad = d.angle_rad[JointIndex(side, kHip)];
      q.knee_rad = d.angle_rad[JointIndex(side, kKnee)];
      q.ankle_rad = d.angle_rad[JointIndex(side, kAnkle)];
      d.com_x_m[side] = ModelCop(body, q);
      d.com_speed_mps[side] =
          s->com_speed[side].Update(d.com_x_m[side], static_cast<float>(dt_us) * kUsToS, tau_s);
    }
  }

  // control law, blended with the seated output in phases 0 and 4
  LoadShare(p, d, dt_us, s);
  std::array<float, kNumJoints> law{};
  std::array<float, kNumJoints> gravity{};
  std::array<float, kNumJoints> seated{};
  ControlLaw(p, d, static_cast<float>(dt_us) * kUsToS, s, &law, &gravity);
  SeatedTorque(p, d, &seated);
  std::array<float, kNumJoints> tau{};
  std::array<bool, kNumJoints> enable{};
  for (int j = 0; j < kNumJoints; ++j) {
    const bool knee = j % kJointsPerLeg == kKnee;
    switch (s->phase) {
      case Phase::kSitting:
        tau[j] = seated[j];
        enable[j] = knee && p.sit_spring_compensation_fraction > 0.0F;
        break;
      case Phase::kSeating:
        tau[j] = s->decay * law[j] + (1.0F - s->decay) * seated[j];
        enable[j] = true;
        break;
      case Phase::kSitToStand: {
        // bumpless start: a cosine blend from the seated output into the law
        const float u = p.rise_ramp_in_us == 0
                            ? 1.0F
                            : Clamp(static_cast<float>(s->time_in_phase_us) /
                                        static_cast<float>(p.rise_ramp_in_us),
                                    0.0F, 1.0F);
        const float w = 0.5F * (1.0F - std::cos(kPi * u));
        tau[j] = w * law[j] + (1.0F - w) * seated[j];
        enable[j] = true;
        break;
      }
      default:
        tau[j] = law[j];
        enable[j] = true;
        break;
    }
  }

  // a stop that lowered him onto the seat hands over to the seated output (as phase 4);
  // the hips go on holding his trunk at the lowering's end posture (stop_seated_hip_hold)
  if (sup.stop_settling) {
    const float w = StopSettleWeight(p, sup);
    for (int j = 0; j < kNumJoints; ++j) {
      if (p.stop_seated_hip_hold && j % kJointsPerLeg == kHip) continue;
      tau[j] = w * tau[j] + (1.0F - w) * seated[j];
    }
  }

  // limits: rating, rate, supervisor switch-off
  for (int j = 0; j < kNumJoints; ++j) {
    const bool off = (sup.joint_off_mask & Bit(j)) != 0 || !Finite(tau[j]);
    if (off || !enable[j]) {
      out.torque_cmd_Nm[j] = 0.0F;
      out.enable[j] = false;
      continue;
    }
    const float limited = Clamp(tau[j], -p.torque_limit_Nm[j], p.torque_limit_Nm[j]);
    const float previous = s->last_enable[j] ? s->last_cmd_Nm[j] : 0.0F;
    const float rate_step =
        p.torque_rate_limit_Nm_per_s[j] * static_cast<float>(dt_us) * kUsToS;
    out.torque_cmd_Nm[j] = Slew(previous, limited, rate_step);
    out.enable[j] = true;
  }
  s->last_cmd_Nm = out.torque_cmd_Nm;
  s->last_enable = out.enable;

  // telemetry
  tm.phase = s->phase;
  tm.reaction = plan.reaction;
  tm.fault_bits = sup.fault_bits;
  tm.joint_fault_mask = sup.joint_fault_mask;
  tm.joint_off_mask = sup.joint_off_mask;
  tm.shoe_fault_mask = sup.shoe_fault_mask;
  tm.start_conditions = start_bits;
  tm.restart_refused = sup.restart_refused;
  tm.time_in_phase_us = s->time_in_phase_us;
  tm.x_cop_m = d.cop.x_cop_m;
  tm.cop_pct = d.cop.cop_pct;
  tm.cop_valid = d.cop_ok;
  tm.foot_cop_m = d.cop.foot_cop_m;
  tm.frf_total_N = d.cop.total_N;
  tm.frf_per_kg_N_per_kg = d.cop.total_N / p.total_mass_kg;
  tm.load_share[kLeft] = s->load_share_left;
  tm.load_share[kRight] = 1.0F - s->load_share_left;
  tm.joint_angle_rad = d.angle_rad;
  tm.joint_speed_rad_s = d.speed_rad_s;
  tm.trunk_angle_rad = s->trunk.trunk_rad;
  tm.trunk_angle_accel_rad = s->accel_pitch_rad;
  tm.knee_ref_rad = s->knee_ref_rad;
  tm.hip_ref_rad = s->hip_ref_rad;
  tm.hip_ref_saturated = s->hip_ref_saturated;
  // telemetry only: the ankle's angle reference where ControlLaw runs a position loop on it
  for (int side = 0; side < kNumSides; ++side) {
    const bool angle_loop = s->phase != Phase::kSitting &&
                            (s->ankle_angle_mode || s->phase == Phase::kStandToSit);
    const float ref = s->ankle_angle_mode ? s->ankle_hold_ref_rad[side] : s->ankle_ref_rad[side];
    tm.ankle_ref_rad[side] = angle_loop ? ref : std::nanf("");
  }
  tm.cop_ref_m = s->cop_ref_m;
  tm.cop_trim_m = s->cop_trim_m;
  tm.gravity_torque_Nm = gravity;
  tm.law_torque_Nm = tau;
  tm.decay = s->decay;
  tm.params_invalid_field = 0;
  return out;
}

}  // namespace halemu::fw
