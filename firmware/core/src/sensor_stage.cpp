// SPDX-License-Identifier: MIT
#include "halemu/fw/sensor_stage.hpp"

#include <cmath>

namespace halemu::fw::step {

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
    float gap_s = 0.0F;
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
        // the first sample after the unit was silent (a lost link): its step is the motion
        // of the whole silence, not of one period (as one period's it read as a runaway
        // when the link came back: both knees switched off mid-rise, B9 + 1.0 s)
        gap_s = js.has_angle && js.since_accept_us > p.unit_timeout_us
                    ? static_cast<float>(js.since_accept_us) * kUsToS
                    : 0.0F;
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
      d->speed_rad_s[j] = js.speed.Update(js.angle_rad, gap_s > dt_s ? gap_s : dt_s, speed_tau);
    } else {
      js.speed.Reset();
      d->speed_rad_s[j] = 0.0F;
    }
  }
  // a stuck pot in a transfer: still while its twin moves (the legs move together along
  // the plan). Not under a stop: held still, the legs no longer move together, and a twin
  // whose own pot drifts (S3) would make this one, healthy and held, look stuck; nor while
  // a rise is finished on one knee (rise_fault.hpp: the knee that is off does not follow)
  const bool transfer = (s->phase == Phase::kSitToStand || s->phase == Phase::kStandToSit) &&
                        !s->hold && !s->supervisor.rise_finish;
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

}  // namespace halemu::fw::step
