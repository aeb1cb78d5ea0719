// SPDX-License-Identifier: MIT
#include "halemu/emu/shoe.hpp"

#include <algorithm>
#include <cmath>

namespace halemu::emu {

double FrfReading(const FrfSensorParams& params, double true_force_N, double noise_N) {
  const double raw = params.gain * std::max(true_force_N, 0.0) + params.offset_N + noise_N;
  const double max_count = std::ldexp(1.0, params.adc_bits) - 1.0;
  const double lsb = params.full_scale_N / max_count;
  const double counts = std::clamp(std::round(raw / lsb), 0.0, max_count);
  return counts * lsb;
}

ShoeNode::ShoeNode(const ShoeParams& params) : params_(params) { Reset(); }

void ShoeNode::Reset() {
  airbag_kg_ = 0.0;
  airbag_started_ = false;
  alive_ = 0;
}

void ShoeNode::Step(double dt_s, double sole_load_N) {
  const double load_kg = std::max(sole_load_N, 0.0) / params_.airbag.gravity_mps2;
  // the first step starts the bag at its load (it has been inflated under him for a while)
  if (!airbag_started_) {
    airbag_kg_ = load_kg;
    airbag_started_ = true;
    return;
  }
  const double alpha = 1.0 - std::exp(-dt_s / params_.airbag.time_constant_s);
  airbag_kg_ += alpha * (load_kg - airbag_kg_);
}

ShoeMeasurement ShoeNode::Measure(const std::array<double, kPadsPerShoe>& pad_normal_N,
                                  NoiseSource& noise) {
  ShoeMeasurement m;
  for (int p = 0; p < kPadsPerShoe; ++p) {
    m.frf_N[p] = FrfReading(params_.pads[p], pad_normal_N[p], noise.Gaussian(params_.pads[p].noise_N));
  }
  const AirBagParams& bag = params_.airbag;
  const double kg = airbag_kg_ + noise.Gaussian(bag.noise_kg);
  m.airbag_kg = std::clamp(std::round(kg / bag.resolution_kg) * bag.resolution_kg, 0.0, bag.max_kg);
  m.alive = alive_;
  alive_ = static_cast<uint8_t>(alive_ + 1);
  return m;
}

}  // namespace halemu::emu
