// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/emu/noise.hpp"
#include "halemu/emu/sampled_channel.hpp"

/// One shoe node: three floor-reaction-force pads (toe 0, ball 1, heel 2) and the sole's
/// air bag (docs/conventions.md, docs/devices.md).
namespace halemu::emu {

/// Pads per shoe.
inline constexpr int kPadsPerShoe = 3;

/// One FRF pad (semiconductor pressure sensor behind an ADC).
struct FrfSensorParams {
  double full_scale_N = 1000.0;  ///< saturation, N, > 0
  int adc_bits = 12;             ///< resolution: full_scale / (2^bits - 1) per count, 4..16
  double noise_N = 1.5;          ///< noise std dev before quantisation, N, >= 0
  double offset_N = 0.0;         ///< zero offset, N
  double gain = 1.0;             ///< scale error (1 = nominal)
};

/// The air bag in the sole: a pneumatic load cell that reads, slowly, the weight borne by
/// this sole in kg (load / g).
struct AirBagParams {
  double time_constant_s = 0.5;  ///< first-order pneumatic lag, > 0
  double noise_kg = 0.3;         ///< noise std dev, kg, >= 0
  double resolution_kg = 0.1;    ///< quantum, kg, > 0
  double max_kg = 250.0;         ///< saturation, kg
  double gravity_mps2 = 9.81;    ///< used to convert N to kg
};

/// Parameters of one shoe node.
struct ShoeParams {
  std::array<FrfSensorParams, kPadsPerShoe> pads{};
  AirBagParams airbag{};
  SamplingParams sampling{1000, 500, 0};
};

/// One sample of a shoe node as it would go on the bus.
struct ShoeMeasurement {
  uint64_t t_us = 0;
  uint32_t seq = 0;
  std::array<double, kPadsPerShoe> frf_N{};  ///< toe, ball, heel; 0..full_scale, quantised
  double airbag_kg = 0.0;  ///< >= 0
  uint8_t alive = 0;
};

/// What one pad reports for a true normal force (N) and a noise draw (N): gain and offset
/// error, noise, clamp to [0, full scale], quantisation to the ADC count. Never negative.
double FrfReading(const FrfSensorParams& params, double true_force_N, double noise_N);

/// The shoe node model.
class ShoeNode {
 public:
  explicit ShoeNode(const ShoeParams& params = {});
  const ShoeParams& Params() const { return params_; }
  void Reset();
  /// Advances the air bag's lag by dt_s under the sole's true vertical load (N, sum of the
  /// pads' normal forces).
  void Step(double dt_s, double sole_load_N);
  /// Takes one sample: pad_normal_N = true normal force on each pad (toe, ball, heel), N.
  ShoeMeasurement Measure(const std::array<double, kPadsPerShoe>& pad_normal_N,
                          NoiseSource& noise);
  /// The air bag's true (lagged, noise-free) reading, kg.
  double AirBagTrueKg() const { return airbag_kg_; }

 private:
  ShoeParams params_;
  double airbag_kg_ = 0.0;
  bool airbag_started_ = false;
  uint8_t alive_ = 0;
};

}  // namespace halemu::emu
