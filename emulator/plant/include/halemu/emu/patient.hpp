// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "halemu/emu/patient_intent.hpp"

/// The patient above his lesion: his arms on the parallel bars and his own trunk control,
/// driven by a behaviour script. He feels nothing below the waist: the behaviour sees only a
/// PatientPerception (time, trunk angle/rate, his hands' forces, the monitor), by type.
namespace halemu::emu {

/// What the monitor in front of him shows (the firmware's telemetry), if anything.
struct MonitorDisplay {
  bool valid = false;  ///< false: monitor blank (no telemetry yet)
  int phase = -1;      ///< firmware phase number as displayed (0 sitting .. 4), -1 unknown
  double x_cop_m = std::numeric_limits<double>::quiet_NaN();  ///< COP shown, m from ankle
  double cop_pct = std::numeric_limits<double>::quiet_NaN();  ///< COP shown, % heel..toe
};

/// Everything the patient can sense. Nothing from his legs, feet or the suit's sensors.
struct PatientPerception {
  double t_s = 0.0;               ///< time since reset, s
  double trunk_angle_rad = 0.0;   ///< trunk pitch from vertical, forward positive (vestibular)
  double trunk_rate_radps = 0.0;  ///< its rate
  double bar_vertical_N = 0.0;    ///< upward force his hands take off his body (both arms)
  double bar_horizontal_N = 0.0;  ///< forward force of the bars on his body (both arms)
  /// Where his shoulders are along the bars and how fast they move (he feels it in his arms
  /// and hands: the bars are fixed), world x, m and m/s.
  double shoulder_x_m = 0.0;
  double shoulder_vx_mps = 0.0;
  double shoulder_z_m = 0.0;  ///< height of his shoulders (felt in his arms), m
  double shoulder_vz_mps = 0.0;
  double seat_force_N = 0.0;  ///< the chair's load on him, felt through his trunk, N
  MonitorDisplay monitor;
};

/// The wrench the bars exert on the trunk through his arms, resolved at the shoulder point:
/// world-frame force (x forward, z up) and a pitch couple about +y (forward positive; 0 from
/// the Patient, kept for fault injection and other arm models).
struct ArmWrench {
  double force_x_N = 0.0;
  double force_z_N = 0.0;
  double moment_y_Nm = 0.0;
};

/// What a script step does.
enum class PatientAction : uint8_t {
  kLeanForward,   ///< trunk to angle_rad over duration_s (smooth), forces unchanged
  kReachForward,  ///< like lean_forward, and releases unloading and pushes: no weight shift
  kHold,          ///< keep the trunk at its current angle
  kFollow,        ///< trunk free (damping only): let the suit move it; forces unchanged
  kUnload,        ///< vertical bar support to fraction x supported weight over duration_s
  kPullForward,   ///< forward pull on the bars to force_N over duration_s
  kPushCopBack,   ///< backward push on the bars to force_N over duration_s (COP moves back)
  kRelax,         ///< trunk free, unloading and pushes released over duration_s; lets go of
                  ///< a grip
  kHoldBars,      ///< grips the bars where his shoulders are now and braces his arms:
                  ///< a horizontal spring-damper (grip_*) on the shoulders, plus any pull/push
  kReleaseBars,   ///< stops bracing (hands stay on the bars for the scripted forces)
};

/// When a script step starts. Steps run in order; a step's trigger is looked at only once
/// the previous step has started.
enum class PatientTrigger : uint8_t {
  kAtTime,         ///< at t = time_s (planned: no reaction time)
  kAfterPrevious,  ///< time_s after the previous step started (planned)
  kOnPhase,        ///< the monitor shows `phase`; acts reaction_time_s later
  kTrunkAbove,     ///< his trunk angle exceeds angle_rad; acts reaction_time_s later
  kTrunkBelow,     ///< his trunk angle falls below angle_rad; acts reaction_time_s later
};

/// One step of the behaviour script.
struct BehaviourStep {
  PatientTrigger trigger = PatientTrigger::kAtTime;
  double time_s = 0.0;             ///< kAtTime / kAfterPrevious
  int phase = 0;                   ///< kOnPhase
  double trigger_angle_rad = 0.0;  ///< kTrunkAbove / kTrunkBelow
  PatientAction action = PatientAction::kHold;
  double angle_rad = 0.0;   ///< lean/reach target trunk angle
  double duration_s = 0.5;  ///< ramp duration, s
  double fraction = 0.0;    ///< unload: fraction of the supported weight, 0..1
  double force_N = 0.0;     ///< pull/push magnitude, N, >= 0
  int line = 0;             ///< scenario line (1-based), for messages
};

/// Which patient model drives the arms (`patient.model`).
enum class PatientModel : uint8_t {
  kScript,    ///< the behaviour script of forces (Patient)
  kFeedback,  ///< intentions and a postural controller (FeedbackPatient, docs/patient.md)
};

/// The patient's capabilities and script.
struct PatientParams {
  PatientModel model = PatientModel::kScript;
  FeedbackPatientParams feedback;  ///< model: feedback only
  double reaction_time_s = 0.2;             ///< to a perceived event (monitor, trunk), 0.15-0.25
  double feedback_delay_s = 0.05;           ///< of his continuous trunk control loop
  double max_vertical_per_arm_N = 300.0;    ///< unloading per arm, >= 0
  double max_horizontal_per_arm_N = 150.0;  ///< pull/push per arm, >= 0
  double max_moment_Nm = 100.0;             ///< trunk pitch couple from both arms, >= 0
  double muscle_time_constant_s = 0.08;     ///< first-order lag of every arm force
  double trunk_kp_Nm_per_rad = 300.0;       ///< his trunk PD (through the arms)
  double trunk_kd_Nms_per_rad = 50.0;
  double trunk_gravity_comp = 1.0;      ///< fraction of the trunk's gravity moment fed forward
  double follow_kd_Nms_per_rad = 20.0;  ///< trunk damping when free (follow / relax)
  /// Braced arms on the bars (hold_bars): shoulder stiffness and damping along the bars,
  /// both arms together (elbows locked, shoulders co-contracted: ~1-3 kN/m), >= 0.
  double grip_stiffness_N_per_m = 2000.0;
  double grip_damping_Ns_per_m = 300.0;
  /// He steadies himself, he does not fight the suit: the grip point follows his shoulders
  /// with this time constant (0: fixed where he gripped), s.
  double grip_follow_time_constant_s = 2.0;
  /// He braces against falling back only: when the suit brings his shoulders forward of the
  /// grip point he goes with it (the grip point moves with him), so the bars never hold him
  /// back against the suit. false: a symmetric spring about the following grip point.
  bool grip_brace_back_only = true;
  double bar_height_m = 0.90;  ///< bar height (for the record; the wrench is not geometric)
  Eigen::Vector3d shoulder_in_root_m{0.0, 0.0, 0.45};  ///< where the wrench acts, root frame
  std::vector<BehaviourStep> script;
};

/// The patient: his own bounded feedback through the arms. Call Step() once per control
/// period. Pure apart from its own state; never throws.
/// Trunk moment = lag( kp (ref - phi(t - feedback_delay)) - comp m g s sin(ref) )
///                - kd phi_dot(t)   (intrinsic damping of co-contracting muscles: no delay),
/// clamped to +-max_moment; free trunk (follow, relax): - follow_kd phi_dot(t).
/// The arms realise it as a force at the shoulder perpendicular to the hip-shoulder line
/// (M / |r|), added to the scripted forces (ramps through the muscle lag); the sum is
/// clamped per arm (Fz in [-2 max_horizontal, 2 max_vertical], |Fx| <= 2 max_horizontal).
/// Gripping (hold_bars) adds grip_k (x_grip - x_shoulder) - grip_d v_shoulder to Fx, on the
/// present (felt) shoulder position: arm stiffness needs no reaction time. x_grip follows
/// x_shoulder through a first-order lag (grip_follow_time_constant_s): the bars resist his
/// sway, not a slow posture change.
/// Hands on parallel bars exert no sagittal couple: the output's moment_y is 0.
class Patient {
 public:
  /// supported_weight_N: (wearer + suit) x g, what unload fractions refer to;
  /// trunk_gravity_moment_Nm: m_trunk g s_trunk, the trunk's gravity moment when horizontal.
  Patient(const PatientParams& params, double supported_weight_N, double trunk_gravity_moment_Nm);
  const PatientParams& Params() const { return params_; }
  /// Holds the trunk at initial_trunk_rad, no bar forces, script from its first step.
  void Reset(double initial_trunk_rad);
  /// One period of dt_s: looks at the script, updates his targets, returns the wrench.
  const ArmWrench& Step(const PatientPerception& now, double dt_s);
  const ArmWrench& Output() const { return output_; }
  /// The trunk moment about the hip (forward positive) his arms realise, N m: the output's
  /// force at the shoulder, less the scripted forces, gives it.
  double TrunkMoment() const { return trunk_moment_Nm_; }
  /// Index of the last started script step, -1 before the first.
  int StartedSteps() const { return next_step_; }
  /// Start time of script step i (s), NaN if not started.
  double StepStartTime(int i) const;

 private:
  struct Ramp {
    double from = 0.0, to = 0.0, t0_s = 0.0, duration_s = 0.0;
    double Value(double t_s) const;
  };
  void StartStep(const BehaviourStep& step, double t_s, const PatientPerception& delayed);
  const PatientPerception& Delayed(double t_s) const;

  PatientParams params_;
  double supported_weight_N_;
  double trunk_gravity_moment_Nm_;
  // script progress
  int next_step_ = 0;
  bool pending_ = false;
  double pending_start_s_ = 0.0;
  double last_start_s_ = 0.0;
  std::vector<double> start_times_;
  // targets
  bool trunk_tracking_ = true;
  bool gripping_ = false;
  double grip_x_m_ = 0.0;  ///< shoulder position where he gripped, world x
  Ramp trunk_;
  Ramp vertical_;
  Ramp horizontal_;
  ArmWrench output_;
  double active_moment_Nm_ = 0.0;  ///< lagged active (stiffness + feedforward) trunk moment
  double trunk_moment_Nm_ = 0.0;   ///< trunk moment realised this period (after the bound)
  double scripted_x_N_ = 0.0;      ///< lagged scripted pull/push
  double scripted_z_N_ = 0.0;      ///< lagged scripted unloading
  // perception history for the delayed trunk loop (ring buffer)
  std::vector<PatientPerception> history_;
  std::size_t history_head_ = 0;
  std::size_t history_count_ = 0;
};

}  // namespace halemu::emu
