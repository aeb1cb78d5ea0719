// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <random>

/// Seeded randomness for the emulated devices: every device (and the wearer's random spasm
/// generator) owns one NoiseSource seeded from (run seed, device id), so one run seed
/// reproduces a run bit for bit and devices never share a stream (adding a device does not
/// change the others' noise). The transforms from raw 64-bit words to real numbers are
/// written out here (not std::*_distribution, whose algorithms differ between standard
/// libraries), so a seed gives the same numbers on every platform.
namespace halemu::emu {

/// Stable device ids (part of the replay contract: changing one changes that device's noise).
namespace device_id {
/// Power unit `index` (0..5, side * 3 + joint) has id kPowerUnitBase + index.
inline constexpr uint64_t kPowerUnitBase = 1;
/// Shoe `side` (0 left, 1 right) has id kShoeBase + side.
inline constexpr uint64_t kShoeBase = 11;
inline constexpr uint64_t kAccelerometer = 21;
inline constexpr uint64_t kSpasmGenerator = 31;
}  // namespace device_id

/// Mixes a run seed and a device id into one 64-bit seed (SplitMix64 finaliser of
/// seed + id * golden ratio). Distinct ids give unrelated streams for the same run seed.
uint64_t DeviceSeed(uint64_t run_seed, uint64_t id);

/// One device's noise stream: std::mt19937_64 plus portable transforms.
class NoiseSource {
 public:
  /// Seeds the stream with DeviceSeed(0, 0) (reseed before use).
  NoiseSource() : NoiseSource(0, 0) {}
  /// Seeds the stream with DeviceSeed(run_seed, id).
  NoiseSource(uint64_t run_seed, uint64_t id);
  /// Restarts the stream from DeviceSeed(run_seed, id).
  void Reseed(uint64_t run_seed, uint64_t id);
  /// Uniform in [0, 1), 53 random bits.
  double Uniform();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  /// Zero-mean normal with standard deviation sigma (Box-Muller); sigma <= 0 returns 0
  /// without consuming the stream.
  double Gaussian(double sigma);

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace halemu::emu
