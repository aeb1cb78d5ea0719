// SPDX-License-Identifier: MIT
#pragma once
// A synthetic wearer for the controller tests: true joint angles, foot loads and COP, trunk
// accelerations, turned into device measurements exactly as docs/conventions.md describes
// them (pot counts, pad forces, air bags, specific force), and a perfect power unit that
// echoes the last command. Written from the conventions, not from the core's code.
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>

#include "halemu/fw/controller.hpp"

namespace halemu::fw::test {

inline constexpr double kG = 9.81;

/// What the synthetic world looks like this period.
struct Scene {
  std::array<double, kNumJoints> angle_rad{};     ///< true joint angles
  std::array<double, kNumSides> foot_load_N{};    ///< vertical load per foot
  std::array<double, kNumSides> foot_cop_m{};     ///< COP per foot from the ankle axis
  double accel_x_mps2 = 0.0;                      ///< trunk acceleration in the world, x
  double accel_z_mps2 = 0.0;                      ///< and z
  std::array<double, 3> accel_bias_mps2{};        ///< accelerometer bias (box frame)
  bool estop = false;
  bool restart = false;
};

/// Pad positions of the default patient (toe, ball, heel).
inline constexpr double kToeX = 0.18;
inline constexpr double kBallX = 0.13;
inline constexpr double kHeelX = -0.05;

/// Splits a foot load at `cop` over the two pads around it (heel-ball or ball-toe).
inline std::array<float, 3> PadForces(double load, double cop) {
  std::array<float, 3> f{0.0F, 0.0F, 0.0F};
  cop = std::fmin(std::fmax(cop, kHeelX), kToeX);
  if (cop <= kBallX) {
    const double w = (cop - kHeelX) / (kBallX - kHeelX);
    f[kBall] = static_cast<float>(load * w);
    f[kHeel] = static_cast<float>(load * (1.0 - w));
  } else {
    const double w = (cop - kBallX) / (kToeX - kBallX);
    f[kToe] = static_cast<float>(load * w);
    f[kBall] = static_cast<float>(load * (1.0 - w));
  }
  return f;
}

/// Nominal pot calibration: counts = 2048 + theta / 1.4490e-3, rounded, clamped to 12 bit.
inline uint16_t PotCounts(double angle_rad) {
  const double c = std::round(2048.0 + angle_rad / 1.4490e-3);
  return static_cast<uint16_t>(std::fmin(std::fmax(c, 0.0), 4095.0));
}

/// Seated: hip 90, knee 90, ankle 0; 2 N/kg on the feet near the ankle.
inline Scene SeatedScene(double mass_kg = 81.0) {
  Scene s;
  for (int side = 0; side < kNumSides; ++side) {
    s.angle_rad[JointIndex(side, kHip)] = M_PI / 2;
    s.angle_rad[JointIndex(side, kKnee)] = M_PI / 2;
    s.angle_rad[JointIndex(side, kAnkle)] = 0.0;
    s.foot_load_N[side] = 0.5 * 2.0 * mass_kg;
    s.foot_cop_m[side] = 0.02;
  }
  return s;
}

/// Leaning forward to stand: trunk +22 deg, COP 9 cm, F = 4.5 N/kg.
inline Scene LeanScene(double mass_kg = 81.0) {
  Scene s = SeatedScene(mass_kg);
  for (int side = 0; side < kNumSides; ++side) {
    s.angle_rad[JointIndex(side, kHip)] = M_PI / 2 + 0.38;
    s.foot_load_N[side] = 0.5 * 4.5 * mass_kg;
    s.foot_cop_m[side] = 0.09;
  }
  return s;
}

/// Drives the core one period at a time from a Scene.
class Rig {
 public:
  explicit Rig(const Params& params = DefaultParams()) : params_(params) {
    check_ = Init(params_, &state_);
    scene_ = SeatedScene(params_.total_mass_kg);
    shown_rad_ = scene_.angle_rad;
    for (int side = 0; side < kNumSides; ++side) bag_kg_[side] = scene_.foot_load_N[side] / kG;
  }

  /// The sole's air bag: a pneumatic load cell, first-order lag of this time constant, s
  /// (the plant's default; the firmware compares the FRF sum through its own copy).
  static constexpr double kAirBagTimeConstantS = 0.5;

  /// Builds this period's inputs from the scene (devices may be altered by `tamper`).
  Inputs MakeInputs() const {
    Inputs in;
    in.t_us = t_us_;
    for (int j = 0; j < kNumJoints; ++j) {
      PowerUnitInput& u = in.power_unit[j];
      u.pot_counts = PotCounts(shown_rad_[j]);
      u.current_A = last_.enable[j] ? last_.torque_cmd_Nm[j] / params_.torque_per_current_Nm_per_A[j]
                                    : 0.0F;
      u.status.enabled = last_.enable[j];
      u.fresh = true;
      u.age_us = 0;
    }
    for (int side = 0; side < kNumSides; ++side) {
      ShoeInput& sh = in.shoe[side];
      sh.frf_N = PadForces(scene_.foot_load_N[side], scene_.foot_cop_m[side]);
      sh.airbag_kg = static_cast<float>(bag_kg_[side]);
      sh.fresh = true;
      sh.age_us = 0;
    }
    // f = R^T (a - g) for a trunk pitched by phi3 = ankle - knee + hip (left leg)
    const double phi = shown_rad_[kAnkle] - shown_rad_[kKnee] + shown_rad_[kHip];
    const double vx = scene_.accel_x_mps2;
    const double vz = scene_.accel_z_mps2 + kG;
    in.accel.specific_force_mps2[0] =
        static_cast<float>(std::cos(phi) * vx - std::sin(phi) * vz + scene_.accel_bias_mps2[0]);
    in.accel.specific_force_mps2[1] = static_cast<float>(scene_.accel_bias_mps2[1]);
    in.accel.specific_force_mps2[2] =
        static_cast<float>(std::sin(phi) * vx + std::cos(phi) * vz + scene_.accel_bias_mps2[2]);
    in.accel.fresh = true;
    in.estop = scene_.estop;
    in.restart_request = scene_.restart;
    return in;
  }

  /// One period; `tamper` may alter the inputs (fault injection) before the core sees them.
  const Outputs& Step(const std::function<void(Inputs&)>& tamper = nullptr) {
    // the body moves at a finite speed towards the scene's posture
    const double step = kPostureSpeedRadS * 1e-6 * params_.control_period_us;
    for (int j = 0; j < kNumJoints; ++j) {
      shown_rad_[j] += std::fmin(std::fmax(scene_.angle_rad[j] - shown_rad_[j], -step), step);
    }
    // the air bags follow the true sole load with their lag
    const double dt_s = 1e-6 * params_.control_period_us;
    const double alpha = 1.0 - std::exp(-dt_s / kAirBagTimeConstantS);
    for (int side = 0; side < kNumSides; ++side) {
      bag_kg_[side] += alpha * (scene_.foot_load_N[side] / kG - bag_kg_[side]);
    }
    Inputs in = MakeInputs();
    if (tamper) tamper(in);
    last_ = halemu::fw::Step(params_, in, &state_);
    t_us_ += params_.control_period_us;
    return last_;
  }

  /// Runs `ms` periods; `each` (optional) may edit the scene before every period.
  void Run(int periods, const std::function<void(Rig&)>& each = nullptr,
           const std::function<void(Inputs&)>& tamper = nullptr) {
    for (int i = 0; i < periods; ++i) {
      if (each) each(*this);
      Step(tamper);
    }
  }

  /// A perfectly tracking wearer: joints at their references, COP at its reference.
  void FollowReferences(double load_per_kg = 7.0) {
    const Telemetry& tm = last_.telemetry;
    for (int side = 0; side < kNumSides; ++side) {
      scene_.angle_rad[JointIndex(side, kKnee)] = tm.knee_ref_rad[side];
      scene_.angle_rad[JointIndex(side, kHip)] = tm.hip_ref_rad[side];
      scene_.foot_load_N[side] = 0.5 * load_per_kg * params_.total_mass_kg;
      scene_.foot_cop_m[side] = tm.cop_ref_m;
    }
  }

  /// Seated quietly until armed, then leans until phase 1; returns periods spent leaning.
  int SitThenStart() {
    scene_ = SeatedScene(params_.total_mass_kg);
    Run(1500);
    scene_ = LeanScene(params_.total_mass_kg);
    int n = 0;
    while (phase() == Phase::kSitting && n < 5000) {
      Step();
      ++n;
    }
    return n;
  }

  /// Brings the wearer to phase 2 with a perfectly tracking rise, then stands 2 s.
  bool StandUp() {
    SitThenStart();
    int n = 0;
    while (phase() == Phase::kSitToStand && n < 20000) {
      FollowReferences();
      Step();
      ++n;
    }
    Run(2000, [](Rig& r) { r.FollowReferences(); });
    return phase() == Phase::kStanding;
  }

  /// Joint speed at which the synthetic body moves to a new scene posture, rad/s.
  static constexpr double kPostureSpeedRadS = 1.5;

  Scene& scene() { return scene_; }
  /// The joint angles the pots currently see.
  const std::array<double, kNumJoints>& shown() const { return shown_rad_; }
  /// Puts the synthetic body at the scene's posture at once (a start in another posture).
  void Teleport() { shown_rad_ = scene_.angle_rad; }
  /// The air bags at the scene's foot loads at once (a start with another load on the feet).
  void SettleAirBags() {
    for (int side = 0; side < kNumSides; ++side) bag_kg_[side] = scene_.foot_load_N[side] / kG;
  }
  State& state() { return state_; }
  const Params& params() const { return params_; }
  const Outputs& last() const { return last_; }
  const Telemetry& tm() const { return last_.telemetry; }
  Phase phase() const { return last_.telemetry.phase; }
  uint64_t t_us() const { return t_us_; }
  ParamCheck init_check() const { return check_; }

 private:
  Params params_;
  State state_{};
  Scene scene_{};
  std::array<double, kNumJoints> shown_rad_{};
  std::array<double, kNumSides> bag_kg_{};
  Outputs last_{};
  uint64_t t_us_ = 1000000;
  ParamCheck check_{};
};

}  // namespace halemu::fw::test
