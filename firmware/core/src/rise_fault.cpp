// SPDX-License-Identifier: MIT
#include "halemu/fw/rise_fault.hpp"

#include "halemu/fw/link_resume.hpp"
#include "halemu/fw/sensing.hpp"

namespace halemu::fw::step {

namespace {
/// A finished rise whose plan has run waits this long for the standing condition (4)
/// (stand_debounce_us and the last of the knees' motion) before it holds him where he is.
constexpr float kFinishSettleUs = 1.0e6F;

/// Both knees' joint bits.
uint8_t KneeMask() {
  return static_cast<uint8_t>(Bit(JointIndex(kLeft, kKnee)) | Bit(JointIndex(kRight, kKnee)));
}

/// The units FaultReaction switches off now: the units' own faults and the pots lost.
uint8_t OffMask(const Derived& d, const State& s) {
  uint8_t off = s.supervisor.unit_fault_mask;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!d.angle_ok[j] && !UnitAdrift(s, j)) off |= Bit(j);
  }
  return off;
}

/// The node timeouts a lost link brings with it (a babbling node starves every frame).
constexpr uint32_t kLinkTimeoutBits =
    kFaultUnitTimeout | kFaultShoeTimeout | kFaultAccelTimeout | kFaultEstop;

/// Some unit is still adrift (its watchdog or the lost link has it).
bool AnyAdrift(const State& s) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (UnitAdrift(s, j)) return true;
  }
  return false;
}
}  // namespace

void NoteLinkFaults(const Inputs& in, const Derived& d, State* s) {
  SupervisorState& sup = s->supervisor;
  if (in.estop && !in.estop_silent) sup.estop_pressed = true;
  const bool link_lost = (d.active_bits & kFaultLinkLost) != 0 || AnyAdrift(*s);
  const uint32_t fresh = d.active_bits & ~sup.fault_bits & kLinkTimeoutBits;
  if (!link_lost || fresh == 0) return;
  // a pressed panel is the therapist's stop, never the link's
  sup.link_timeout_bits |= fresh & ~(sup.estop_pressed ? static_cast<uint32_t>(kFaultEstop) : 0U);
}

bool LinkFaultsOnly(const SupervisorState& sup) {
  const uint32_t bits = sup.fault_bits & ~kStartOnlyFaults;
  if ((bits & kFaultLinkLost) == 0) return false;
  if (sup.estop_pressed && (bits & kFaultEstop) != 0) return false;
  return (bits & ~(kFaultLinkLost | sup.link_timeout_bits)) == 0;
}

namespace {
/// The latched faults finishing cannot ride (the link's timeouts are the link's: bit 24).
uint32_t Unridable(const SupervisorState& sup) {
  return sup.fault_bits & ~(RiseFinishBits() | sup.link_timeout_bits);
}
}  // namespace

float RiseHeightFraction(const Params& p, const Derived& d, const State& s) {
  const float standing_m = p.shank_length_m + p.thigh_length_m;
  const float span_m = standing_m - s.hip_height_at_rise_start_m;
  if (span_m <= 0.0F) return 1.0F;
  return Clamp((HipHeight(p, d.angle_rad) - s.hip_height_at_rise_start_m) / span_m, 0.0F, 1.0F);
}

uint32_t RiseFinishBits() {
  return kFaultUnitTimeout | kFaultUnitReported | kFaultJointSpeed | kFaultTorqueTracking |
         kFaultOvercurrent | kFaultLinkLost | kFaultPartialTorque | kFaultAsymmetry |
         kFaultTrackingError | kFaultTransferTimeout | kStartOnlyFaults;
}

bool OverHisFeet(const Params& p, const Derived& d, const State& s) {
  if (!d.cop_ok || !ShoesHealthy(d, s)) return false;
  if (d.cop.total_N < p.rise_finish_min_frf_N_per_kg * p.total_mass_kg) return false;
  // the support polygon's x extent: the rear-most heel pad to the front-most toe pad
  float heel_m = p.pad_x_m[kHeel];
  float toe_m = p.pad_x_m[kToe];
  for (int side = 0; side < kNumSides; ++side) {
    const float h = p.pad_x_m[side * kPadsPerShoe + kHeel];
    const float t = p.pad_x_m[side * kPadsPerShoe + kToe];
    if (h > heel_m) heel_m = h;
    if (t < toe_m) toe_m = t;
  }
  const float lo_m = heel_m + p.rise_finish_margin_m;
  const float hi_m = toe_m - p.rise_finish_margin_m;
  const float com_m = MeanModelCom(p, d);
  return d.cop.x_cop_m >= lo_m && d.cop.x_cop_m <= hi_m && com_m >= lo_m && com_m <= hi_m;
}

bool FinishCapable(const Derived& d, uint8_t off_mask) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (!d.angle_ok[j]) return false;
  }
  if ((off_mask & ~KneeMask()) != 0) return false;
  return off_mask != KneeMask();
}

void DecideRiseFault(const Params& p, const Derived& d, State* s) {
  SupervisorState& sup = s->supervisor;
  const uint32_t bits = sup.fault_bits;
  if (bits == 0) {
    sup.rise_fault_decided = false;
    sup.rise_finish = false;
    sup.rise_finish_up = false;
    sup.rise_fault_waiting = false;
    sup.link_timeout_bits = 0;
    sup.estop_pressed = false;
    return;
  }
  if (!p.rise_fault_finish) return;
  if (!sup.rise_fault_decided) {
    // decided in the period the first fault latches, in the rise only (a fault seated or
    // standing is not a rise's)
    if (s->phase != Phase::kSitToStand || s->rise_reversing || sup.rise_return) return;
    // the link's faults alone: decided when every unit is back, by his state then (a hold
    // meanwhile)
    // (a shoe whose timeout has latched stays unusable: no use waiting for it)
    const bool link_out = AnyAdrift(*s);
    if (p.rise_fault_wait_link && LinkFaultsOnly(sup) && link_out) {
      if (!sup.rise_fault_waiting) {
        sup.rise_fault_waiting = true;
        sup.rise_wait_from_us = s->time_in_phase_us;
      }
      if (s->time_in_phase_us - sup.rise_wait_from_us < p.rise_fault_link_wait_max_us) return;
    }
    sup.rise_fault_waiting = false;
    sup.rise_fault_decided = true;
    // the link's faults alone with every unit back: the rise's own controller, whole, takes
    // him on from where he is once the seat has let him go (the feet carry him); the CoM
    // test is for a rise finished without a unit. Lowering him from there with every unit
    // working fell: his CoM went behind his heels on the way down (B2 + B2, B9 at rise +
    // 1.0 and + 1.4 s: 0.62-0.99 m/s onto the chair)
    const bool whole = p.rise_fault_link_finishes && LinkFaultsOnly(sup) && !AnyAdrift(*s) &&
                       OffMask(d, *s) == 0 && d.cop_ok && ShoesHealthy(d, *s) &&
                       d.cop.total_N >= p.rise_finish_min_frf_N_per_kg * p.total_mass_kg &&
                       RiseHeightFraction(p, d, *s) >= p.rise_finish_link_min_height_fraction;
    sup.rise_finish = Unridable(sup) == 0 && (bits & ~kStartOnlyFaults) != 0 &&
                      FinishCapable(d, OffMask(d, *s)) && (whole || OverHisFeet(p, d, *s));
    sup.finish_share_left = s->load_share_left;
    return;
  }
  // a later fault finishing cannot ride: the stop's own reaction (the lowering) from here
  if (sup.rise_finish && (Unridable(sup) != 0 || !FinishCapable(d, OffMask(d, *s)))) {
    sup.rise_finish = false;
  }
  // up without the standing condition (4) (the knee that is off not straight): the plan's
  // time run and kFinishSettleUs more for (4) to be met; then he is held in phase 1.
  // Latched: held, a knee that bends again is the hold's to bring back, not the rise's
  if (sup.rise_finish && !sup.rise_finish_up && s->phase == Phase::kSitToStand) {
    const float plan_us = s->knee_plan[kLeft].duration_s * 1.0e6F;
    sup.rise_finish_up = static_cast<float>(s->plan_time_us) >= plan_us + kFinishSettleUs;
  }
}

void ApplyRiseFinish(const State& s, ReactionPlan* r) {
  // waiting for the link: held where he is (the units hold on their own meanwhile)
  if (s.supervisor.rise_fault_waiting && r->hold && s.phase == Phase::kSitToStand) {
    r->lower = false;
    r->reaction = Reaction::kHold;
    return;
  }
  if (!s.supervisor.rise_finish || !r->hold) return;
  // arrived: standing's own references take him upright for kFinishSettleUs (a hold from
  // the rise's last references froze his hips at 42 deg, his shanks tipped back onto the
  // chair and his CoM 3 cm behind his heels), then the hold
  if (s.phase == Phase::kStanding) {
    if (static_cast<float>(s.time_in_phase_us) < kFinishSettleUs) {
      r->hold = false;
      r->reaction = Reaction::kInhibitStart;
    }
    return;
  }
  if (s.phase != Phase::kSitToStand) return;
  r->lower = false;
  if (s.supervisor.rise_finish_up) {
    r->reaction = Reaction::kHold;
  } else {
    r->hold = false;
    r->reaction = Reaction::kInhibitStart;
  }
}

void ShareOffKnee(const Params& p, uint32_t dt_us, State* s) {
  SupervisorState& sup = s->supervisor;
  const bool on_feet = s->phase == Phase::kSitToStand || s->phase == Phase::kStanding;
  const bool left_off = (sup.joint_off_mask & Bit(JointIndex(kLeft, kKnee))) != 0;
  const bool right_off = (sup.joint_off_mask & Bit(JointIndex(kRight, kKnee))) != 0;
  if (!sup.rise_finish || !on_feet || left_off == right_off) {
    sup.finish_share_left = s->load_share_left;
    return;
  }
  const float target = left_off ? 1.0F - p.rise_finish_leg_share : p.rise_finish_leg_share;
  const float alpha =
      LowPassAlpha(static_cast<float>(dt_us) * kUsToS, p.load_share_time_constant_s);
  sup.finish_share_left += alpha * (target - sup.finish_share_left);
  s->load_share_left = sup.finish_share_left;
}

void FinishAnkles(const Params& p, const Derived& d, const State& s,
                  std::array<float, kNumJoints>* tau) {
  const SupervisorState& sup = s.supervisor;
  const bool on_feet = s.phase == Phase::kSitToStand || s.phase == Phase::kStanding;
  const bool left_off = (sup.joint_off_mask & Bit(JointIndex(kLeft, kKnee))) != 0;
  const bool right_off = (sup.joint_off_mask & Bit(JointIndex(kRight, kKnee))) != 0;
  if (!sup.rise_finish || !on_feet || left_off == right_off) return;
  const int a = JointIndex(left_off ? kLeft : kRight, kAnkle);
  const int other = JointIndex(left_off ? kRight : kLeft, kAnkle);
  // The CoM law gives each ankle the torque of half the feet's load (control_law.cpp); the
  // two ankles' sum is shared in the ratio of the feet's loads instead, the COP of both feet
  // the same, as the free knee's foot unloads when he comes up (a foot carries 5 % of him at
  // the end of the rise; with half the sum on the loaded ankle only, at its heel limit, his
  // shanks tipped back onto the chair). Each foot's share stays within its own heel limit.
  // And a soft position loop on the other ankle's angle (ankle_hold gains: a foot that
  // carries little is only its own 0.017 kg m^2, on which the descent's 300 N m/rad
  // limit-cycled at 21 Hz against the torque rate limit)
  const int side = left_off ? kLeft : kRight;
  const float own_N = d.cop.foot_load_N[side];
  const float other_N = d.cop.foot_load_N[1 - side];
  const float sum_N = own_N + other_N;
  const float own_fraction = d.cop_ok && sum_N > 1.0F ? Clamp(own_N / sum_N, 0.0F, 1.0F) : 0.5F;
  const float both_Nm = 2.0F * (*tau)[other];
  (*tau)[other] = (1.0F - own_fraction) * both_Nm;
  (*tau)[a] = own_fraction * both_Nm +
              p.ankle_hold_kp_Nm_per_rad * (d.angle_rad[other] - d.angle_rad[a]) -
              p.ankle_hold_kd_Nms_per_rad * d.speed_rad_s[a];
}

float StandingKneeRad(const Derived& d, const State& s, float both_max_rad) {
  const SupervisorState& sup = s.supervisor;
  const int kl = JointIndex(kLeft, kKnee);
  const int kr = JointIndex(kRight, kKnee);
  const bool left_off = (sup.joint_off_mask & Bit(kl)) != 0;
  const bool right_off = (sup.joint_off_mask & Bit(kr)) != 0;
  if (!sup.rise_finish || left_off == right_off) return both_max_rad;
  return d.angle_rad[left_off ? kr : kl];
}

}  // namespace halemu::fw::step
