// SPDX-License-Identifier: MIT
#include "halemu/emu/accelerometer.hpp"

#include <algorithm>
#include <cmath>

namespace halemu::emu {

Eigen::Vector3d SpecificForce(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& a_W,
                              double gravity_mps2) {
  const Eigen::Vector3d g_W(0.0, 0.0, -gravity_mps2);
  return R_WB.transpose() * (a_W - g_W);
}

Accelerometer::Accelerometer(const AccelParams& params) : params_(params) { Reset(); }

void Accelerometer::Reset() {
  started_ = false;
  last_velocity_W_.setZero();
  filtered_.setZero();
  alive_ = 0;
}

void Accelerometer::Step(double dt_s, const Eigen::Isometry3d& X_WR, const Eigen::Vector3d& v_W,
                         const Eigen::Vector3d& w_W) {
  // velocity of the box point
  const Eigen::Vector3d lever_W = X_WR.linear() * params_.position_in_root_m;
  const Eigen::Vector3d v_box_W = v_W + w_W.cross(lever_W);
  // finite-difference acceleration; rest on the first step
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  if (started_ && dt_s > 0.0) a_W = (v_box_W - last_velocity_W_) / dt_s;
  last_velocity_W_ = v_box_W;
  const Eigen::Vector3d f = SpecificForce(X_WR.linear(), a_W, params_.gravity_mps2);
  // first-order filter (starts at its input)
  if (!started_) {
    filtered_ = f;
    started_ = true;
    return;
  }
  const double alpha = 1.0 - std::exp(-2.0 * M_PI * params_.bandwidth_Hz * dt_s);
  filtered_ += alpha * (f - filtered_);
}

AccelMeasurement Accelerometer::Measure(NoiseSource& noise) {
  AccelMeasurement m;
  const double max_count = std::ldexp(1.0, params_.adc_bits) - 1.0;
  const double lsb = 2.0 * params_.range_mps2 / max_count;
  for (int i = 0; i < 3; ++i) {
    const double raw = filtered_[i] + params_.bias_mps2[i] + noise.Gaussian(params_.noise_mps2);
    const double clamped = std::clamp(raw, -params_.range_mps2, params_.range_mps2);
    m.specific_force_mps2[i] = std::round(clamped / lsb) * lsb;
  }
  m.alive = alive_;
  alive_ = static_cast<uint8_t>(alive_ + 1);
  return m;
}

}  // namespace halemu::emu
