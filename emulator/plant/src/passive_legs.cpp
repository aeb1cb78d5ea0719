// SPDX-License-Identifier: MIT
#include "halemu/emu/passive_legs.hpp"

#include <algorithm>
#include <cmath>

namespace halemu::emu {

namespace {
constexpr double kDegPerRad = 180.0 / M_PI;
}

LegArray RienerEdrichMoments(const LegArray& q_rad) {
  // their angles: degrees, ankle plantarflexion positive
  const double phi_h = q_rad[0] * kDegPerRad;
  const double phi_k = q_rad[1] * kDegPerRad;
  const double phi_a = -q_rad[2] * kDegPerRad;
  // Riener & Edrich 1999, hip, knee and ankle moments (their signs)
  const double m_hip = std::exp(1.4655 - 0.0034 * phi_k - 0.0750 * phi_h) -
                       std::exp(1.3403 - 0.0226 * phi_k + 0.0305 * phi_h) + 8.072;
  const double m_knee = std::exp(1.800 - 0.0460 * phi_a - 0.0352 * phi_k + 0.0217 * phi_h) -
                        std::exp(-3.971 - 0.0004 * phi_a + 0.0495 * phi_k - 0.0128 * phi_h) -
                        4.820 + std::exp(2.220 - 0.150 * phi_k);
  const double m_ankle = std::exp(2.1016 - 0.0843 * phi_a - 0.0176 * phi_k) -
                         std::exp(-7.9763 + 0.1949 * phi_a + 0.0008 * phi_k) - 1.792;
  // back to ours: ankle dorsiflexion positive
  return {m_hip, m_knee, -m_ankle};
}

double EndStopTorque(double q_rad, double qd_radps, double lower_rad, double upper_rad,
                     double stiffness_Nm_per_rad, double damping_Nms_per_rad) {
  if (q_rad > upper_rad) {
    const double tau = -stiffness_Nm_per_rad * (q_rad - upper_rad) - damping_Nms_per_rad * qd_radps;
    return std::min(tau, 0.0);
  }
  if (q_rad < lower_rad) {
    const double tau = -stiffness_Nm_per_rad * (q_rad - lower_rad) - damping_Nms_per_rad * qd_radps;
    return std::max(tau, 0.0);
  }
  return 0.0;
}

double KneeSpringTorque(const KneeSpringParams& params, double knee_rad) {
  if (!params.present || !(knee_rad > 0.0)) return 0.0;
  const double r = params.moment_arm_m;
  return -r * (params.preload_N + params.stiffness_N_per_m * r * knee_rad);
}

std::vector<SpasmBurst> DrawSpasms(const RandomSpasmParams& params, double horizon_s,
                                   NoiseSource& noise) {
  std::vector<SpasmBurst> bursts;
  if (!(params.rate_per_min > 0.0)) return bursts;
  const double rate_per_s = params.rate_per_min / 60.0;
  // Poisson process: exponential gaps
  double t = 0.0;
  for (;;) {
    t += -std::log(1.0 - noise.Uniform()) / rate_per_s;
    if (t >= horizon_s) break;
    SpasmBurst b;
    b.onset_s = t;
    b.duration_s = noise.Uniform(params.duration_min_s, params.duration_max_s);
    const double magnitude = noise.Uniform(params.torque_min_Nm, params.torque_max_Nm);
    double sign = params.direction >= 0 ? 1.0 : -1.0;
    if (params.direction == 0) sign = noise.Uniform() < 0.5 ? -1.0 : 1.0;
    b.torque_Nm = sign * magnitude;
    b.side = noise.Uniform() < 0.5 ? 0 : 1;
    bursts.push_back(b);
  }
  return bursts;
}

double SpasmTorque(const std::vector<SpasmBurst>& bursts, int side, double t_s) {
  double tau = 0.0;
  for (const SpasmBurst& b : bursts) {
    if ((b.side == side || b.side == 2) && t_s >= b.onset_s && t_s < b.onset_s + b.duration_s) {
      tau += b.torque_Nm;
    }
  }
  return tau;
}

std::array<PassiveTorques, 3> PassiveLegTorques(const PassiveLegParams& legs,
                                                const KneeSpringParams& spring,
                                                const LegArray& q_rad, const LegArray& qd_radps,
                                                double knee_spasm_Nm) {
  std::array<PassiveTorques, 3> out{};
  // elastic moments over the clamped (fitted) range
  if (legs.elastic) {
    LegArray q_fit{};
    for (int j = 0; j < 3; ++j) {
      q_fit[j] = std::clamp(q_rad[j], legs.formula_lower_rad[j], legs.formula_upper_rad[j]);
    }
    const LegArray m = RienerEdrichMoments(q_fit);
    for (int j = 0; j < 3; ++j) out[j].elastic_Nm = m[j];
  }
  // damping and end stops
  for (int j = 0; j < 3; ++j) {
    out[j].damping_Nm = -legs.damping_Nms_per_rad[j] * qd_radps[j];
    out[j].stop_Nm = EndStopTorque(q_rad[j], qd_radps[j], legs.lower_rad[j], legs.upper_rad[j],
                                   legs.stop_stiffness_Nm_per_rad, legs.stop_damping_Nms_per_rad);
  }
  // knee: suit spring and spasm
  out[1].spring_Nm = KneeSpringTorque(spring, q_rad[1]);
  out[1].spasm_Nm = knee_spasm_Nm;
  return out;
}

}  // namespace halemu::emu
