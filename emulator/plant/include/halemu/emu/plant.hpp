// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "halemu/emu/accelerometer.hpp"
#include "halemu/emu/hoist.hpp"
#include "halemu/emu/noise.hpp"
#include "halemu/emu/passive_legs.hpp"
#include "halemu/emu/patient.hpp"
#include "halemu/emu/patient_feedback.hpp"
#include "halemu/emu/physics_backend.hpp"
#include "halemu/emu/power_unit.hpp"
#include "halemu/emu/sampled_channel.hpp"
#include "halemu/emu/scenario.hpp"
#include "halemu/emu/shoe.hpp"
#include "halemu/emu/wearer_body.hpp"

/// The world runner: one scenario's wearer, suit, chair, bars and hoist over a physics
/// engine, with every emulated device. Lockstep, deterministic for a seed:
///   plant.ApplyCommands(cmds); plant.Advance(); meas = plant.Measurements();
///   truth = plant.Truth();
/// Knows no firmware and no bus types: whoever consumes the device outputs (the firmware
/// core in-process, CAN adapters later) reads the plain structs below.
namespace halemu::emu {

/// A foot "carries load" above this, N: the plant's A-P support edges and COP, and the 3-D
/// oracle's support polygon.
inline constexpr double kLoadedFoot_N = 10.0;

/// The newest sample of every device available to a consumer now (seq 0: none yet).
struct PlantMeasurements {
  std::array<PowerUnitMeasurement, kNumJoints> power_units{};  ///< index side * 3 + joint
  std::array<ShoeMeasurement, 2> shoes{};                      ///< left 0, right 1
  AccelMeasurement accel{};
};

/// Ground truth at the current time (SI, world frame, x forward z up, signs of
/// docs/conventions.md). COP values are NaN when the feet carry less than 1 N.
struct PlantTruth {
  uint64_t t_us = 0;
  std::array<double, kNumJoints> q_rad{};            ///< joint angles
  std::array<double, kNumJoints> qd_radps{};         ///< joint rates
  std::array<double, kNumJoints> tau_cmd_Nm{};       ///< last command each unit accepted
  std::array<double, kNumJoints> tau_applied_Nm{};   ///< unit's joint torque (motor + gear)
  std::array<double, kNumJoints> tau_motor_Nm{};     ///< after limits and the current loop
  std::array<double, kNumJoints> tau_passive_Nm{};   ///< legs + spring + spasm + stops
  std::array<PassiveTorques, kNumJoints> passive{};  ///< its parts
  std::array<bool, kNumJoints> unit_enabled{};
  std::array<PowerUnitFault, kNumJoints> unit_fault{};
  std::array<double, kNumPads> pad_normal_N{};  ///< true normal force per pad (side*3+pad)
  std::array<double, kNumPads> pad_x_m{};       ///< pad centre x, world
  std::array<double, 2> sole_load_N{};          ///< sum of a shoe's pad normal forces
  std::array<double, 2> ankle_x_m{};            ///< ankle axis x per side, world
  double x_cop_m = 0.0;  ///< COP from the (mean) ankle axis, forward positive
  double cop_pct = 0.0;  ///< 0 % at the heel pads, 100 % at the toe pads (means of both feet)
  double support_heel_x_m = 0.0;  ///< rear edge of the support (rearmost loaded heel pad), world
  double support_toe_x_m = 0.0;   ///< front edge (foremost loaded toe pad), world
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();  ///< over the last period
  double trunk_angle_rad = 0.0;  ///< root pitch from vertical, forward positive
  double trunk_rate_radps = 0.0;
  Eigen::Vector3d pelvis_m = Eigen::Vector3d::Zero();  ///< root link origin (mid-hip)
  Eigen::Vector3d pelvis_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d shoulder_m = Eigen::Vector3d::Zero();  ///< where the arms' wrench acts, world
  Eigen::Vector3d shoulder_velocity_mps = Eigen::Vector3d::Zero();
  double seat_force_N = 0.0;   ///< vertical force of the chair on the body
  double hoist_force_N = 0.0;  ///< sling tension
  ArmWrench arms;              ///< the bars' wrench on the trunk
  Eigen::Vector3d accel_true_mps2 = Eigen::Vector3d::Zero();  ///< true specific force, box
  std::array<double, 2> airbag_true_kg{};
  /// Links whose kOther colliders touched anything during the last period.
  std::vector<std::string> other_contacts;

  // --- the medio-lateral signals (issue 18; docs/outputs.md, "The medio-lateral columns"):
  // the planar body gives its own values (its pads and CoM have a y too) and 0 for the
  // degrees of freedom it lacks (roll, yaw, the passive joints) ---
  bool body_3d = false;                   ///< which body ran (wearer.body)
  std::array<double, kNumPads> pad_y_m{};  ///< pad centre y, world
  std::array<double, 2> ankle_y_m{};       ///< ankle axis origin y per side, world
  /// COP from the mid-point of the ankle axes, positive to his left (NaN < 1 N on the feet)
  double y_cop_m = 0.0;
  /// The same from the shoes' measured FRF readings at the pads' positions (NaN < 1 N)
  double y_cop_meas_m = 0.0;
  double pelvis_roll_rad = 0.0;  ///< root roll (RollYaw): positive raises his left side
  double pelvis_yaw_rad = 0.0;   ///< root yaw: positive turns him to his left
  /// Each bar's force on him, left 0, right 1 (their sum is `arms`' force), world, N; 0 for
  /// a hand that is released or reaching (hand_grip.hpp)
  std::array<Eigen::Vector3d, 2> hand_force_N{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  /// The 3-D body: each hand's grip (state, bar)
  std::array<HandGrip, 2> hand_grip{};
  /// The 3-D body: where each hand's force acts, world: its shoulder joint (x and z of a
  /// parallel bar, all of the front bar's; the arm as a strut), and the hand centre (the
  /// parallel bar's y)
  std::array<Eigen::Vector3d, 2> hand_force_at_m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> hand_m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  /// The traced passive joints' angles, index name * 2 + side (kTracedPassiveNames), rad;
  /// 0 where the body has no such joint
  std::array<double, 2 * kNumTracedPassive> passive_joint_q_rad{};
};

/// The seam for fault injection (a later issue): the Plant calls these where a real fault
/// acts. The defaults change nothing. Ground truth always records what really happened
/// (the true angles, the torque really applied), so the oracle is never fooled.
class DeviceHooks {
 public:
  virtual ~DeviceHooks() = default;
  /// A command reaching power unit `unit` at t_us: modify it, or return false to lose it.
  virtual bool OnCommand(int /*unit*/, uint64_t /*t_us*/, PowerUnitCommand* /*command*/) {
    return true;
  }
  /// The joint torque power unit `unit` applies during the physics step starting at t_us
  /// (after its motor model): modify it (runaway, lost torque, locked drive).
  virtual void OnUnitTorque(int /*unit*/, uint64_t /*t_us*/, double* /*joint_torque_Nm*/) {}
  /// False while power unit `unit` has no power or is booting at t_us: the unit is held in
  /// its power-on state (PowerUnit::Reset: no watchdog, no safe-state action, disabled).
  virtual bool UnitPowered(int /*unit*/, uint64_t /*t_us*/) { return true; }
  /// A sample just taken (before its latency): modify it (stuck, offset, noise, bit flips),
  /// or return false to drop it (the node stays silent for that sample).
  virtual bool OnPowerUnitSample(int /*unit*/, PowerUnitMeasurement* /*sample*/) { return true; }
  virtual bool OnShoeSample(int /*side*/, ShoeMeasurement* /*sample*/) { return true; }
  virtual bool OnAccelSample(AccelMeasurement* /*sample*/) { return true; }
  /// Wearer faults: an extra knee torque of the wearer's own (a spasm) on joint `joint`
  /// (side * 3 + 1) during the physics step starting at t_us, N m, flexion positive; the
  /// truth records it as the joint's spasm torque.
  virtual void OnWearerTorque(int /*joint*/, uint64_t /*t_us*/, double* /*spasm_Nm*/) {}
  /// Wearer faults: the bars' wrench on his trunk this period (he leans back, lets go).
  virtual void OnArmWrench(uint64_t /*t_us*/, ArmWrench* /*arms*/) {}
};

/// The world runner. Construction throws (ScenarioError / std::runtime_error /
/// std::invalid_argument) on a bad scenario, body or engine name; nothing afterwards throws.
class Plant {
 public:
  /// Builds the body (generated from wearer height and mass, or the scenario's URDF), the
  /// environment (floor, chair) and the engine ("bullet"), then Reset(scenario.seed).
  Plant(const Scenario& scenario, std::string_view engine);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// Back to t = 0 with every noise stream seeded from `seed`: initial posture, settling
  /// (scenario start.settle_s, motors off, not recorded), devices and patient reset.
  void Reset(uint64_t seed);
  /// The six commands arriving now (index side * 3 + joint). A unit that gets no command
  /// for its timeout turns its torque off.
  void ApplyCommands(const std::array<PowerUnitCommand, kNumJoints>& commands);
  /// One unit's command arriving now (a bus adapter delivering frames one by one).
  void ApplyCommand(int unit, const PowerUnitCommand& command);
  /// The same, from a plain array (index side * 3 + joint).
  void ApplyCommands(const PowerUnitCommand (&commands)[kNumJoints]);
  /// Installs fault-injection hooks (not owned; nullptr removes them). Survives Reset().
  void SetDeviceHooks(DeviceHooks* hooks) { hooks_ = hooks; }
  /// What the monitor in front of the patient shows from now on (the firmware telemetry).
  void SetMonitor(const MonitorDisplay& display);
  /// Advances one control period (scenario control_period_us).
  void Advance();
  /// Advances by duration_us in whole control periods (rounded down), the same commands
  /// standing (no new ones arrive: a long call lets the units time out, as on the bus).
  void Advance(uint64_t duration_us);

  uint64_t TimeUs() const { return t_us_; }
  double TimeS() const { return static_cast<double>(t_us_) * 1e-6; }
  /// True once the scenario's duration has elapsed.
  bool Finished() const;
  uint64_t ControlPeriodUs() const { return scenario_.control_period_us; }
  const PlantMeasurements& Measurements() const { return measurements_; }
  const PlantTruth& Truth() const { return truth_; }
  const Scenario& GetScenario() const { return scenario_; }
  const BodyModel& Body() const { return body_; }
  const Environment& GetEnvironment() const { return env_; }
  /// (wearer + suit) mass, kg.
  double TotalMassKg() const { return total_mass_kg_; }
  /// The spasm bursts of this run (scripted + drawn from the seed).
  const std::vector<SpasmBurst>& Spasms() const { return spasms_; }
  const Patient& GetPatient() const { return patient_; }
  /// The 3-D body's hands: what each does now.
  const GripSchedule& Grips() const { return grips_; }
  /// The feedback patient (patient.model: feedback; idle otherwise).
  const FeedbackPatient& GetFeedbackPatient() const { return feedback_patient_; }
  /// The engine (tests; stepping it directly bypasses the plant).
  PhysicsBackend& Backend() { return *backend_; }

 private:
  void PhysicsStep(bool sample_devices);
  void SampleDevices(const BodyState& state);
  void UpdateTruth(double period_s);
  /// The bars' wrench on the trunk this step: the planar body at the mid-shoulder point,
  /// the 3-D body each hand's force at its own shoulder (wearer_body.hpp).
  void ApplyArms(const Eigen::Isometry3d& X_WR);
  /// Teleports the body to the initial state: the planar body as it is, the 3-D body with
  /// its hands on the bars (ArmsOnBars).
  void PlaceBody(const BodyState& state);
  /// The 3-D body: each hand held on its bar (BarGrip: hand-shoulder spring, no net force
  /// on a parallel bar, the bar's own force on the front bar), reaching for one, or open
  /// (plant_hands.cpp).
  void HoldHandsOnBars(const Eigen::Isometry3d& X_WR);
  /// The medio-lateral part of the truth (after UpdateTruth's sagittal part).
  void UpdateLateralTruth();
  PatientPerception Perceive() const;
  /// One period of whichever patient model the scenario names.
  ArmWrench StepPatient(const PatientPerception& p, double period_s);

  Scenario scenario_;
  BodyModel body_;
  Environment env_;
  std::unique_ptr<PhysicsBackend> backend_;
  double h_s_ = 0.001;
  uint64_t h_us_ = 1000;
  double total_mass_kg_ = 0.0;
  // body indices
  int root_ = 0;
  std::array<int, 2> ankle_link_{};
  std::array<int, kNumPads> pad_link_{};
  std::array<Eigen::Vector3d, kNumPads> pad_in_link_m_{};
  std::array<int, 2 * kNumTracedPassive> traced_passive_{};  ///< model links, -1: none
  /// each traced passive joint's index in the engine's passive coordinates
  /// (BodyModel::PassiveLinks order), -1: none
  std::array<int, 2 * kNumTracedPassive> traced_passive_slot_{};
  std::array<double, 2> shoulder_y_m_{};  ///< 3-D body: each shoulder joint's y in the root
  std::array<ArmChain, 2> arms_3d_{};     ///< 3-D body: the arms (upper -1: none)
  BarGrip grip_;                          ///< 3-D body: how the hands stay on the bars
  std::array<double, 2> bar_y_m_{};       ///< 3-D body: each bar's y, world
  std::array<double, 2> bar_lateral_N_{};  ///< 3-D body: each bar's y force on him, this step
  GripSchedule grips_{BarsSpec{}};         ///< 3-D body: what each hand does (scenario bars)
  double front_bar_x_m_ = 0.0;             ///< 3-D body: the front bar's world x
  /// 3-D body, a hand on the front bar: the bar's point it closed on, and the locked arm
  /// (shoulder to hand, world) it holds there
  std::array<Eigen::Vector3d, 2> front_grip_m_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> front_arm_m_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  /// 3-D body: each front-bar hand's force on him this step (at its shoulder), N
  std::array<Eigen::Vector3d, 2> front_bar_N_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // models
  PassiveLegParams passive_;
  std::array<PowerUnit, kNumJoints> units_;
  std::array<ShoeNode, 2> shoes_;
  Accelerometer accel_;
  Patient patient_;
  FeedbackPatient feedback_patient_;
  std::vector<SpasmBurst> spasms_;
  // device timing and noise
  std::array<SampledChannel<PowerUnitMeasurement>, kNumJoints> unit_channels_;
  std::array<SampledChannel<ShoeMeasurement>, 2> shoe_channels_;
  SampledChannel<AccelMeasurement> accel_channel_;
  std::array<NoiseSource, kNumJoints> unit_noise_;
  std::array<NoiseSource, 2> shoe_noise_;
  NoiseSource accel_noise_;
  // run state
  uint64_t t_us_ = 0;
  bool settling_ = false;
  /// The settle's hold (StartSpec::settle_hold): the built posture's joint angles.
  std::array<double, kNumJoints> settle_hold_q_rad_{};
  MonitorDisplay monitor_;
  ArmWrench arms_;
  std::array<Eigen::Vector3d, 2> hands_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  HoistForce hoist_;
  ContactReport contacts_;
  std::vector<std::string> period_other_contacts_;
  std::array<PassiveTorques, kNumJoints> passive_now_{};
  std::array<double, kNumJoints> unit_torque_now_{};  ///< what each unit really applied
  DeviceHooks* hooks_ = nullptr;
  PlantMeasurements measurements_;
  PlantTruth truth_;
};

}  // namespace halemu::emu
