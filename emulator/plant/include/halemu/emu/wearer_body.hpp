// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "halemu/emu/patient.hpp"
#include "halemu/emu/patient_intent.hpp"
#include "halemu/emu/physics_backend.hpp"
#include "halemu/emu/scenario.hpp"

/// Which body a run's wearer has (`wearer.body: planar | 3d`, issue 18) and the signals only
/// a 3-D body has: the medio-lateral COP, pelvis roll and yaw, each hand's force, the passive
/// joints' angles. The planar body gives the same signals (its values, or zero where it has
/// no such degree of freedom: docs/outputs.md, "The medio-lateral columns").
namespace halemu::emu {

/// The extra passive joints of the 3-D body that the trace records, in column order
/// (theta_<name>_<l|r>_true): hip ab/adduction, hip rotation, subtalar, shoulder, elbow.
inline constexpr int kNumTracedPassive = 5;
/// Their joint-name stems (the 3-D URDF names them <stem>_<l|r>).
inline constexpr const char* kTracedPassiveNames[kNumTracedPassive] = {
    "hip_abd", "hip_rot", "subtalar", "shoulder", "elbow"};

/// The wearer's body: the scenario's URDF (wearer.urdf; read as a 3-D URDF with
/// wearer.body: 3d) or the body generated from wearer.height_m / mass_kg (BuildBodyUrdf or
/// BuildBody3dUrdf). Throws std::runtime_error / std::invalid_argument naming the source.
BodyModel LoadWearerBody(const Scenario& scenario);

/// How the body is attached to the world: planar for the planar body, floating for the 3-D
/// one (every engine builds both: docs/engines.md, "Floating root").
RootJoint WearerRoot(const Scenario& scenario, std::string_view engine);

/// "planar" or "3d" (summary.json's body_model).
const char* BodyModelName(WearerSpec::Body body);

/// Each hand's force on his body (world, N), index left 0, right 1: the feedback patient's
/// own hands when they add up to the arms' wrench the plant applies (a fault hook may have
/// changed it), else the wrench split half and half (the scripted patient's two bars carry
/// alike). The bars exert no lateral force in this model (y = 0).
std::array<Eigen::Vector3d, 2> SplitHands(const ArmWrench& arms,
                                          const std::array<HandForce, 2>* feedback_hands);

/// How the 3-D body's hands stay on their parallel bars (issue 18). The bars run along x at
/// bar_height_m, one under each shoulder's start position (the arms have no ab/adduction, so
/// the bars are at shoulder width). Each hand is held on its bar by a spring-damper toward
/// its grip point, the point of the bar at reach_fraction of the arm's length from the
/// shoulder (slid along the bar with him): along x and z it acts between hand and shoulder
/// (his arm muscles holding the arm's posture: equal and opposite, no net force on him; the
/// bars' sagittal force on him is the patient's wrench, at the shoulders); along y it is the
/// bar itself holding the closed hand (an external force: the bars steady him sideways).
struct BarGrip {
  double bar_height_m = 0.85;    ///< 0.53 x stature for the 160 cm trial patient
  double reach_fraction = 0.92;  ///< shoulder-to-hand distance / (upper arm + forearm)
  double stiffness_N_per_m = 2000.0;
  double damping_Ns_per_m = 40.0;
};

/// The links and lengths of one arm of the 3-D body.
struct ArmChain {
  int upper = -1;  ///< the upper arm link (child of shoulder_<s>), -1: no arm
  int fore = -1;   ///< the forearm link (child of elbow_<s>), carries the hand
  Eigen::Vector3d shoulder_in_root_m = Eigen::Vector3d::Zero();  ///< shoulder joint, root frame
  Eigen::Vector3d hand_in_fore_m = Eigen::Vector3d::Zero();      ///< hand centre, forearm frame
  double upper_length_m = 0.0;                                   ///< shoulder to elbow
  double fore_length_m = 0.0;                                    ///< elbow to hand centre
};

/// Both arms of a model (left 0, right 1); upper -1 when the model has no such arm.
std::array<ArmChain, 2> FindArms(const BodyModel& model);

/// The point of the bar the hand holds for a shoulder at shoulder_W: on the bar's line (y =
/// bar_y_m, z = bar height), forward of the shoulder so the shoulder-hand distance in the
/// sagittal plane is reach_fraction of the arm (below the shoulder if the bar is out of reach).
Eigen::Vector3d BarGripPoint(const ArmChain& arm, const Eigen::Vector3d& shoulder_W, double bar_y_m,
                             const BarGrip& grip);

/// A floating state from a planar one (root pose, the six joints), every passive joint at 0
/// but the arms': shoulder and elbow flexion (two-link inverse kinematics in the sagittal
/// plane) that put each hand on its BarGripPoint.
FloatingState ArmsOnBars(const BodyModel& model, const BodyState& state, const BarGrip& grip);

/// Per traced passive joint and side (index name * 2 + side), its model link (-1: none, the
/// planar body).
std::array<int, 2 * kNumTracedPassive> TracedPassiveLinks(const BodyModel& model);

/// The medio-lateral COP from pad normal forces (N, index side * 3 + pad) at world pad y
/// positions, from mid_y_m: sum F_i (y_i - mid) / sum F_i, positive to his left; NaN when the
/// feet carry 1 N or less. The firmware's own COP formula (it forms only the A-P one).
double LateralCop(const std::array<double, 6>& pad_force_N, const std::array<double, 6>& pad_y_m,
                  double mid_y_m);

/// Roll and yaw of a link orientation in the Z-Y-X (yaw-pitch-roll) decomposition, rad: roll
/// right-handed about the forward axis (positive raises his left side: he leans to his
/// right), yaw about world +z (positive turns him to his left). Upright: both 0.
Eigen::Vector2d RollYaw(const Eigen::Matrix3d& rotation);

}  // namespace halemu::emu
