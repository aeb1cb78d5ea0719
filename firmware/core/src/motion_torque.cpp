// SPDX-License-Identifier: MIT
#include "halemu/fw/motion_torque.hpp"

#include "halemu/fw/model.hpp"
#include "halemu/fw/sensing.hpp"

namespace halemu::fw::step {

MotionTorque MotionImpliedTorque(const Params& p, const Derived& d, const State& s) {
  MotionTorque m;
  // on his feet: the transfers and standing, the feet carrying the stated part of him (the
  // seat no longer does, so the model's foot on the floor under the whole chain holds)
  const bool on_feet = s.phase == Phase::kSitToStand || s.phase == Phase::kStanding ||
                       s.phase == Phase::kStandToSit;
  const float min_N = p.partial_torque_motion_min_load_N_per_kg * p.total_mass_kg;
  if (!on_feet || !d.cop_ok || !ShoesHealthy(d, s) || d.cop.total_N < min_N) return m;
  for (int side = 0; side < kNumSides; ++side) {
    const int h = JointIndex(side, kHip);
    const int k = JointIndex(side, kKnee);
    const int a = JointIndex(side, kAnkle);
    if (!d.own_angle[h] || !d.own_angle[k] || !d.own_angle[a]) continue;
    const float share = side == kLeft ? s.load_share_left : 1.0F - s.load_share_left;
    LegAngles q;
    q.hip_rad = d.angle_rad[h];
    q.knee_rad = d.angle_rad[k];
    q.ankle_rad = d.angle_rad[a];
    const GravityTorque g = GravityCompensation(LegModel(p, share), q, p.gravity_mps2);
    m.torque_Nm[h] = g.hip_Nm;
    m.torque_Nm[k] = g.knee_Nm - KneeSpringTorque(p, q.knee_rad);
    // Only the hip is judged. The knee: near full extension standing its stop and ligaments
    // carry him, rising the bars and the seat's edge do; the law's knee command and this
    // estimate differ by 17-43 N m, even in sign, in nominal runs of the trial patient. The
    // ankle (the floor's moment about it, -F x_cop of its foot): that is the suit's torque
    // plus his passive ankle stiffness, which the model does not know, 8-12 N m apart in the
    // analytic plant's nominal rise (docs/safety.md, "Partial torque loss in the motion")
    m.torque_Nm[a] = -d.cop.foot_load_N[side] * d.cop.foot_cop_m[side];
    m.valid[h] = true;
  }
  return m;
}

void CheckMotionTorque(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d) {
  if (!p.partial_torque_motion) return;
  const MotionTorque motion = MotionImpliedTorque(p, *d, *s);
  const float alpha =
      LowPassAlpha(static_cast<float>(dt_us) * kUsToS, p.partial_torque_motion_filter_s);
  for (int j = 0; j < kNumJoints; ++j) {
    const PowerUnitInput& u = in.power_unit[j];
    UnitLinkState& link = s->supervisor.unit_link[j];
    const float cmd = s->last_enable[j] ? s->last_cmd_Nm[j] : 0.0F;
    const bool judged = motion.valid[j] && u.fresh && !u.comm_error && !link.adrift &&
                        u.status.enabled && Abs(cmd) >= p.partial_torque_min_Nm;
    if (!judged) {
      // the filters restart from the next judged sample: no stale estimate is compared
      link.motion_filtered = false;
      link.partial_motion.Update(true, false, dt_us, p.partial_torque_motion_debounce_us);
      continue;
    }
    if (!link.motion_filtered) {
      link.motion_Nm = motion.torque_Nm[j];
      link.motion_cmd_Nm = cmd;
      link.motion_filtered = true;
    }
    link.motion_Nm += alpha * (motion.torque_Nm[j] - link.motion_Nm);
    link.motion_cmd_Nm += alpha * (cmd - link.motion_cmd_Nm);
    // what the joint receives in the command's direction, short of the command by more
    // than the fraction and the model's margin
    const float sign = link.motion_cmd_Nm >= 0.0F ? 1.0F : -1.0F;
    const float received = sign * link.motion_Nm;
    const bool bad = received < (1.0F - p.partial_torque_fraction) * Abs(link.motion_cmd_Nm) -
                                    p.partial_torque_motion_margin_Nm;
    if (link.partial_motion.Update(true, bad, dt_us, p.partial_torque_motion_debounce_us)) {
      d->active_bits |= kFaultPartialTorque;
    }
  }
}

}  // namespace halemu::fw::step
