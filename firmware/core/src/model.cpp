// SPDX-License-Identifier: MIT
#include "halemu/fw/model.hpp"

#include <cmath>

namespace halemu::fw {
namespace {

// Combined CoM distance of a body segment and the suit frame on it.
float CombinedCom(float m_a, float s_a, float m_b, float s_b) {
  const float m = m_a + m_b;
  return m > 0.0F ? (m_a * s_a + m_b * s_b) / m : 0.0F;
}

float Clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

}  // namespace

LinkModel WholeBodyModel(const Params& p) {
  // both legs' shank and thigh, the whole HAT with the suit's waist parts
  LinkModel m = LegModel(p, 1.0F);
  m.m1_kg *= 2.0F;
  m.m2_kg *= 2.0F;
  return m;
}

LinkModel LegModel(const Params& p, float hat_share) {
  LinkModel m;
  m.m1_kg = p.shank_mass_kg + p.suit_shank_mass_kg;
  m.s1_m = CombinedCom(p.shank_mass_kg, p.shank_com_m, p.suit_shank_mass_kg, p.suit_shank_com_m);
  m.m2_kg = p.thigh_mass_kg + p.suit_thigh_mass_kg;
  m.s2_m = CombinedCom(p.thigh_mass_kg, p.thigh_com_m, p.suit_thigh_mass_kg, p.suit_thigh_com_m);
  m.m3_kg = hat_share * (p.hat_mass_kg + p.suit_waist_mass_kg);
  m.s3_m = CombinedCom(p.hat_mass_kg, p.hat_com_m, p.suit_waist_mass_kg, p.suit_waist_com_m);
  m.l1_m = p.shank_length_m;
  m.l2_m = p.thigh_length_m;
  return m;
}

float ModelCop(const LinkModel& m, const LegAngles& q) {
  // absolute link angles, forward tilt positive
  const float phi1 = q.ankle_rad;
  const float phi2 = q.ankle_rad - q.knee_rad;
  const float phi3 = phi2 + q.hip_rad;
  // moment coefficients: x_com * M = a sin(phi1) + b sin(phi2) + c sin(phi3)
  const float a = m.m1_kg * m.s1_m + (m.m2_kg + m.m3_kg) * m.l1_m;
  const float b = m.m2_kg * m.s2_m + m.m3_kg * m.l2_m;
  const float c = m.m3_kg * m.s3_m;
  const float total = m.m1_kg + m.m2_kg + m.m3_kg;
  return (a * std::sin(phi1) + b * std::sin(phi2) + c * std::sin(phi3)) / total;
}

HipFromCop HipForCop(const LinkModel& m, float ankle_rad, float knee_rad, float x_cop_m,
                     float trunk_min_rad, float trunk_max_rad) {
  HipFromCop out;
  const float phi1 = ankle_rad;
  const float phi2 = ankle_rad - knee_rad;
  const float a = m.m1_kg * m.s1_m + (m.m2_kg + m.m3_kg) * m.l1_m;
  const float b = m.m2_kg * m.s2_m + m.m3_kg * m.l2_m;
  const float c = m.m3_kg * m.s3_m;
  const float total = m.m1_kg + m.m2_kg + m.m3_kg;
  // solve c sin(phi3) = M x - a sin(phi1) - b sin(phi2) on the upright branch |phi3| < pi/2
  float v = c > 0.0F ? (total * x_cop_m - a * std::sin(phi1) - b * std::sin(phi2)) / c : 2.0F;
  if (!(v >= -1.0F && v <= 1.0F)) {
    out.saturated = true;
    v = Clamp(v, -1.0F, 1.0F);
  }
  float phi3 = std::asin(v);
  // keep the trunk inside the allowed lean
  if (phi3 < trunk_min_rad || phi3 > trunk_max_rad) {
    out.saturated = true;
    phi3 = Clamp(phi3, trunk_min_rad, trunk_max_rad);
  }
  out.hip_rad = phi3 - phi2;
  return out;
}

GravityTorque GravityCompensation(const LinkModel& m, const LegAngles& q, float g) {
  const float phi1 = q.ankle_rad;
  const float phi2 = q.ankle_rad - q.knee_rad;
  const float phi3 = phi2 + q.hip_rad;
  // gravity moments of the links above each joint, V = g sum m_i z_i
  const float s1 = std::sin(phi1);
  const float s2 = std::sin(phi2);
  const float s3 = std::sin(phi3);
  const float above_hip = m.m3_kg * m.s3_m * s3;
  const float above_knee = m.m2_kg * m.s2_m * s2 + m.m3_kg * (m.l2_m * s2 + m.s3_m * s3);
  const float above_ankle =
      m.m1_kg * m.s1_m * s1 + m.m2_kg * (m.l1_m * s1 + m.s2_m * s2) +
      m.m3_kg * (m.l1_m * s1 + m.l2_m * s2 + m.s3_m * s3);
  // tau_j = dV/dtheta_j: dphi/dtheta_ankle = (1,1,1), knee = (0,-1,-1), hip = (0,0,1)
  GravityTorque t;
  t.ankle_Nm = -g * above_ankle;
  t.knee_Nm = g * above_knee;
  t.hip_Nm = -g * above_hip;
  return t;
}

float KneeSpringTorque(const Params& p, float knee_rad) {
  if (knee_rad <= 0.0F) return 0.0F;
  const float r = p.knee_spring_arm_m;
  return -r * (p.knee_spring_preload_N + p.knee_spring_stiffness_N_per_m * r * knee_rad);
}

}  // namespace halemu::fw
