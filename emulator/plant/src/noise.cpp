// SPDX-License-Identifier: MIT
#include "halemu/emu/noise.hpp"

#include <cmath>

namespace halemu::emu {

uint64_t DeviceSeed(uint64_t run_seed, uint64_t id) {
  // SplitMix64 (Steele, Lea, Flood 2014) over seed + id * golden ratio.
  uint64_t z = run_seed + (id + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

NoiseSource::NoiseSource(uint64_t run_seed, uint64_t id) { Reseed(run_seed, id); }

void NoiseSource::Reseed(uint64_t run_seed, uint64_t id) {
  engine_.seed(DeviceSeed(run_seed, id));
  has_spare_ = false;
  spare_ = 0.0;
}

double NoiseSource::Uniform() {
  // top 53 bits -> [0, 1)
  return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);
}

double NoiseSource::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

double NoiseSource::Gaussian(double sigma) {
  if (!(sigma > 0.0)) return 0.0;
  if (has_spare_) {
    has_spare_ = false;
    return sigma * spare_;
  }
  // Box-Muller on (0, 1] x [0, 1)
  const double u1 = 1.0 - Uniform();
  const double u2 = Uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * M_PI * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return sigma * radius * std::cos(angle);
}

}  // namespace halemu::emu
