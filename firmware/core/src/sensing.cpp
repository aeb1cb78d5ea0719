// SPDX-License-Identifier: MIT
#include "halemu/fw/sensing.hpp"

#include <cmath>

namespace halemu::fw {
namespace {
constexpr float kTwoPi = 6.28318530718F;
// a foot with less load than this has no COP of its own
constexpr float kFootMinLoadN = 1.0F;
// longest sample gap the trunk filter integrates over in one step, s (the accelerometer
// timeout is 20 ms; beyond that the sample is a new start, not a continuation)
constexpr float kMaxSampleGapS = 0.05F;
}  // namespace

float DecodePot(uint16_t counts, float offset_counts, float scale_rad_per_count) {
  return (static_cast<float>(counts) - offset_counts) * scale_rad_per_count;
}

CopEstimate ComputeCop(const std::array<float, kNumSides * kPadsPerShoe>& frf_N,
                       const std::array<float, kNumSides * kPadsPerShoe>& pad_x_m,
                       float min_load_N) {
  CopEstimate c;
  float moment = 0.0F;
  float pct_sum = 0.0F;
  float pct_weight = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    // (11): force-weighted pad position of this foot
    float load = 0.0F;
    float foot_moment = 0.0F;
    for (int pad = 0; pad < kPadsPerShoe; ++pad) {
      const int i = side * kPadsPerShoe + pad;
      load += frf_N[i];
      foot_moment += frf_N[i] * pad_x_m[i];
    }
    c.foot_load_N[side] = load;
    if (load >= kFootMinLoadN) {
      c.foot_cop_m[side] = foot_moment / load;
      // percent of this foot's polygon (heel 0, toe 100), weighted by its load
      const float heel = pad_x_m[side * kPadsPerShoe + kHeel];
      const float toe = pad_x_m[side * kPadsPerShoe + kToe];
      pct_sum += load * 100.0F * (c.foot_cop_m[side] - heel) / (toe - heel);
      pct_weight += load;
      // (12): F_side C_side summed
      moment += load * c.foot_cop_m[side];
      c.total_N += load;
    }
  }
  c.valid = c.total_N >= min_load_N && c.total_N > 0.0F;
  if (c.total_N > 0.0F) {
    c.x_cop_m = moment / c.total_N;
    c.cop_pct = pct_sum / pct_weight;
  }
  return c;
}

float AccelPitch(const std::array<float, 3>& f) { return std::atan2(-f[0], f[2]); }

float LowPassAlpha(float dt_s, float tau_s) {
  if (tau_s <= 0.0F) return 1.0F;
  return dt_s / (tau_s + dt_s);
}

float TimeConstantFromCutoff(float cutoff_Hz) {
  return cutoff_Hz > 0.0F ? 1.0F / (kTwoPi * cutoff_Hz) : 0.0F;
}

float FilteredDerivative::Update(float x, float dt_s, float tau_s) {
  // prime on the first sample: no derivative yet
  if (!primed || dt_s <= 0.0F) {
    last_value = x;
    primed = true;
    return derivative;
  }
  const float raw = (x - last_value) / dt_s;
  derivative += LowPassAlpha(dt_s, tau_s) * (raw - derivative);
  last_value = x;
  return derivative;
}

void FilteredDerivative::Reset() {
  primed = false;
  derivative = 0.0F;
}

void TrunkFilter::Update(float pots_trunk_rad, float accel_pitch_rad, float accel_norm_mps2,
                         bool accel_ok, bool learn, float dt_s, const Params& p) {
  const bool quiet = std::fabs(accel_norm_mps2 - p.gravity_mps2) <= p.trunk_accel_gate_mps2;
  // time since the previous sample (capped: a sample after a long silence is one step of at
  // most kMaxSampleGapS, not a jump to the accelerometer)
  since_sample_s += dt_s;
  if (since_sample_s > kMaxSampleGapS) since_sample_s = kMaxSampleGapS;
  // first good sample at rest (|f| near g): start from the accelerometer directly
  if (!primed && accel_ok && quiet) {
    bias_rad = accel_pitch_rad - pots_trunk_rad;
    primed = true;
  } else if (accel_ok && quiet && learn) {
    // slow correction towards the accelerometer, over the time this sample stands for
    const float alpha = LowPassAlpha(since_sample_s, p.trunk_time_constant_s);
    bias_rad += alpha * ((accel_pitch_rad - pots_trunk_rad) - bias_rad);
  }
  if (accel_ok) since_sample_s = 0.0F;
  trunk_rad = pots_trunk_rad + bias_rad;
}

bool Debouncer::Update(bool condition, uint32_t dt_us, uint32_t debounce_us) {
  // saturating accumulation of the time the condition has held
  if (!condition) {
    held_us = 0;
  } else if (held_us < 0xF0000000U) {
    held_us += dt_us;
  }
  return condition && held_us >= debounce_us;
}

bool SampleDebouncer::Update(bool sample, bool bad, uint32_t dt_us, uint32_t debounce_us) {
  // a new sample replaces the verdict; without one the last verdict stands for this period
  if (sample) last_bad = bad;
  return time.Update(last_bad, dt_us, debounce_us);
}

void SampleDebouncer::Forget() {
  last_bad = false;
  time.held_us = 0;
}

bool FrameWindow::Update(bool frame, bool rejected, uint32_t window, uint32_t limit) {
  // a period without a frame of this node leaves the window as it is
  if (frame) {
    history = static_cast<uint16_t>((history << 1U) | (rejected ? 1U : 0U));
    if (frames < 16U) ++frames;
  }
  return limit > 0U && Rejected(window) >= limit;
}

uint32_t FrameWindow::Rejected(uint32_t window) const {
  // popcount of the newest `window` bits
  const uint32_t w = window > 16U ? 16U : window;
  uint32_t bits = history & static_cast<uint32_t>((1UL << w) - 1UL);
  uint32_t n = 0;
  while (bits != 0U) {
    bits &= bits - 1U;
    ++n;
  }
  return n;
}

}  // namespace halemu::fw
