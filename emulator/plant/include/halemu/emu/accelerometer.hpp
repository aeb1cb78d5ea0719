// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Geometry>

#include "halemu/emu/noise.hpp"
#include "halemu/emu/sampled_channel.hpp"

/// The triaxial accelerometer in the waist box, fixed to the root link (pelvis + trunk).
namespace halemu::emu {

/// Specific force in the box frame: f = R^T (a - g_W) with g_W = (0, 0, -g), so upright at
/// rest it reads (0, 0, +g) and pitched forward by phi at rest (-g sin phi, 0, g cos phi)
/// (docs/conventions.md). R_WB = box orientation in the world, a_W = box acceleration.
Eigen::Vector3d SpecificForce(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& a_W,
                              double gravity_mps2);

/// Parameters of the accelerometer.
struct AccelParams {
  /// Box position in the root link frame, m (behind and above the pelvis origin).
  Eigen::Vector3d position_in_root_m{-0.12, 0.0, 0.10};
  Eigen::Vector3d bias_mps2 = Eigen::Vector3d::Zero();  ///< constant bias, box frame
  double noise_mps2 = 0.03;   ///< white noise std dev per axis, m/s^2, >= 0
  double range_mps2 = 4.0 * 9.80665;  ///< +-4 g full scale: clamps here
  int adc_bits = 12;          ///< quantum = 2 range / (2^bits - 1)
  double bandwidth_Hz = 100.0;  ///< first-order anti-alias/digital filter, > 0
  double gravity_mps2 = 9.81;
  SamplingParams sampling{1000, 500, 0};
};

/// One sample as it would go on the bus.
struct AccelMeasurement {
  uint64_t t_us = 0;
  uint32_t seq = 0;
  std::array<double, 3> specific_force_mps2{};  ///< box frame, quantised, within +-range
  uint8_t alive = 0;
};

/// The accelerometer model: the box point's velocity from the root link's (origin velocity +
/// omega x lever), acceleration by finite differences over each physics step, specific force
/// through a first-order filter; Measure() adds bias, noise, range and quantisation.
class Accelerometer {
 public:
  explicit Accelerometer(const AccelParams& params = {});
  const AccelParams& Params() const { return params_; }
  void Reset();
  /// Advances by dt_s with the root link's pose X_WR, origin velocity v_W and angular
  /// velocity w_W at the end of the step. The first call after Reset() assumes rest.
  void Step(double dt_s, const Eigen::Isometry3d& X_WR, const Eigen::Vector3d& v_W,
            const Eigen::Vector3d& w_W);
  /// True (filtered, noise-free) specific force in the box frame, m/s^2.
  const Eigen::Vector3d& TrueSpecificForce() const { return filtered_; }
  AccelMeasurement Measure(NoiseSource& noise);

 private:
  AccelParams params_;
  bool started_ = false;
  Eigen::Vector3d last_velocity_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d filtered_ = Eigen::Vector3d::Zero();
  uint8_t alive_ = 0;
};

}  // namespace halemu::emu
