// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <vector>

#include "halemu/emu/noise.hpp"

/// The paralysed legs and the suit's passive parts: every torque the body feels at its joints
/// besides the power units. Engine-neutral; added to the motor torques every physics step.
/// Signs and indexing follow docs/conventions.md: torques positive in flexion (ankle:
/// dorsiflexion), joint within a leg hip 0, knee 1, ankle 2.
namespace halemu::emu {

/// Angles or torques of one leg, indexed hip 0, knee 1, ankle 2.
using LegArray = std::array<double, 3>;

/// Passive elastic joint moments of Riener & Edrich 1999 (J Biomech 32:539, eqs. for hip,
/// knee and ankle), converted to our convention. Their angles are degrees, hip and knee
/// flexion positive, ankle *plantarflexion* positive, moments positive in the same sense;
/// ours are radians with ankle dorsiflexion positive, so phi_A = -deg(theta_ankle) and
/// tau_ankle = -M_A. The knee's last exponent is 0.150 (a public port's 1.50 is a typo).
/// Angles are used as given (no clamping): see PassiveLegModel for the validity range.
/// @param q_rad hip, knee, ankle angles of one leg, rad
/// @return hip, knee, ankle torques on the distal segment, N m, flexion positive
LegArray RienerEdrichMoments(const LegArray& q_rad);

/// Unilateral stiff, damped penalty torque of an anatomical end stop: zero inside
/// [lower, upper]; beyond upper, tau = -k (q - upper) - d qd, never pulling further in
/// (clamped to <= 0); mirrored below lower (clamped to >= 0).
double EndStopTorque(double q_rad, double qd_radps, double lower_rad, double upper_rad,
                     double stiffness_Nm_per_rad, double damping_Nms_per_rad);

/// The suit's knee spring (docs/conventions.md): a tension coil spring on a wire over a
/// pulley of radius r, stretched by flexion; extension torque only.
struct KneeSpringParams {
  bool present = true;                 ///< false: suit without spring
  double stiffness_N_per_m = 26480.0;  ///< k, paper (Tsukahara 2010)
  double preload_N = 123.6;            ///< F0, initial tension, paper
  double moment_arm_m = 0.030;         ///< r, pulley radius (ours; conventions.md)
};

/// tau = -r (F0 + k r theta) for theta > 0, else 0 (N m, flexion positive).
double KneeSpringTorque(const KneeSpringParams& params, double knee_rad);

/// One involuntary torque burst at the knee (spasticity): a step of torque_Nm (flexion
/// positive, so an extensor spasm is negative) from onset_s for duration_s.
struct SpasmBurst {
  double onset_s = 0.0;     ///< s since reset, >= 0
  double duration_s = 0.5;  ///< s, > 0
  double torque_Nm = -20.0;  ///< N m, |.| typically 10-40
  int side = 2;             ///< 0 left, 1 right, 2 both
};

/// Random spasm bursts drawn at reset from the run seed (device id kSpasmGenerator):
/// a Poisson process with the given rate; each burst's torque magnitude and duration are
/// uniform in their ranges, its side uniform over {left, right}.
struct RandomSpasmParams {
  double rate_per_min = 0.0;  ///< mean bursts per minute, 0 = none
  double torque_min_Nm = 10.0;
  double torque_max_Nm = 40.0;
  double duration_min_s = 0.2;
  double duration_max_s = 1.0;
  /// -1: extensor (negative torque), +1: flexor, 0: each burst's sign drawn at random.
  int direction = -1;
};

/// Draws the random bursts over [0, horizon_s) from `noise` (a pure function of its state).
std::vector<SpasmBurst> DrawSpasms(const RandomSpasmParams& params, double horizon_s,
                                   NoiseSource& noise);

/// Sum of the burst torques acting on `side`'s knee at t_s, N m.
double SpasmTorque(const std::vector<SpasmBurst>& bursts, int side, double t_s);

/// Passive joint model of one leg (both legs use the same parameters).
struct PassiveLegParams {
  bool elastic = true;  ///< Riener & Edrich moments on/off
  /// Angles fed to RienerEdrichMoments are clamped to this range, rad (hip, knee, ankle in
  /// our signs). Outside it their exponentials reach hundreds of N m; the end stops take
  /// over there. Roughly the ranges their fits were identified over.
  LegArray formula_lower_rad{-0.35, -0.09, -0.70};
  LegArray formula_upper_rad{2.18, 2.09, 0.52};
  /// Linear joint damping, N m s/rad, 0..5 (knee ~0.4: relaxed denervated knee).
  LegArray damping_Nms_per_rad{0.5, 0.4, 0.3};
  /// Anatomical end stops, rad (hip -20..+135 deg, knee -5..+135 deg, ankle -40..+25 deg).
  /// The Plant takes them from the body model's joint limits when it has them.
  LegArray lower_rad{-0.349, -0.087, -0.698};
  LegArray upper_rad{2.356, 2.356, 0.436};
  double stop_stiffness_Nm_per_rad = 300.0;  ///< end-stop penalty stiffness
  double stop_damping_Nms_per_rad = 3.0;     ///< end-stop penalty damping
};

/// The parts of one joint's passive torque (N m, flexion positive), for the trace.
struct PassiveTorques {
  double elastic_Nm = 0.0;
  double damping_Nm = 0.0;
  double stop_Nm = 0.0;
  double spring_Nm = 0.0;  ///< knee spring (knee only)
  double spasm_Nm = 0.0;   ///< spasm burst (knee only)
  double Total() const { return elastic_Nm + damping_Nm + stop_Nm + spring_Nm + spasm_Nm; }
};

/// Every passive torque on one leg's three joints at state (q, qd) with the given knee spasm
/// torque. Pure function.
std::array<PassiveTorques, 3> PassiveLegTorques(const PassiveLegParams& legs,
                                                const KneeSpringParams& spring,
                                                const LegArray& q_rad, const LegArray& qd_radps,
                                                double knee_spasm_Nm);

}  // namespace halemu::emu
