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
// the time spent unaligned stops counting here (saturation only), s
constexpr float kUnalignedSaturationS = 3600.0F;
// the alignment window is complete within this of its nominal length, s (a tenth of a
// period: 0.3 s of 2 ms sample gaps summed in float completes after 150 gaps, not 151)
constexpr float kAlignWindowSlackS = 1.0e-4F;

// Makes the sample (accel - pots difference, pot chain) the alignment window's first.
void StartAlignment(TrunkFilter* f, float diff_rad, float pots_rad) {
  f->align_samples = 1;
  f->align_elapsed_s = 0.0F;
  f->align_first_diff_rad = diff_rad;
  f->align_first_pots_rad = pots_rad;
  f->align_sum_diff_rad = 0.0F;
  f->align_diff_min_rad = 0.0F;
  f->align_diff_max_rad = 0.0F;
  f->align_pots_min_rad = 0.0F;
  f->align_pots_max_rad = 0.0F;
}

// Adds a quiet sample taken `gap_s` after the window's previous one. A sample that widens
// the spread of the difference or of the pot chain beyond its limit starts a new window
// from itself. Returns true when the window spans trunk_align_window_s.
bool AddAlignmentSample(TrunkFilter* f, float diff_rad, float pots_rad, float gap_s,
                        const Params& p) {
  if (f->align_samples == 0) {
    StartAlignment(f, diff_rad, pots_rad);
    return p.trunk_align_window_s <= kAlignWindowSlackS;
  }
  // spreads with this sample, relative to the first (small numbers: no cancellation)
  const float d = diff_rad - f->align_first_diff_rad;
  const float q = pots_rad - f->align_first_pots_rad;
  const float d_min = std::fmin(f->align_diff_min_rad, d);
  const float d_max = std::fmax(f->align_diff_max_rad, d);
  const float q_min = std::fmin(f->align_pots_min_rad, q);
  const float q_max = std::fmax(f->align_pots_max_rad, q);
  if (d_max - d_min > p.trunk_align_spread_max_rad ||
      q_max - q_min > p.trunk_align_pots_spread_max_rad) {
    // not at rest over the window: start again from this sample
    StartAlignment(f, diff_rad, pots_rad);
    return false;
  }
  // the sample belongs to the window
  f->align_diff_min_rad = d_min;
  f->align_diff_max_rad = d_max;
  f->align_pots_min_rad = q_min;
  f->align_pots_max_rad = q_max;
  f->align_sum_diff_rad += d;
  f->align_elapsed_s += gap_s;
  ++f->align_samples;
  return f->align_elapsed_s >= p.trunk_align_window_s - kAlignWindowSlackS;
}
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
  const bool after_gap = since_sample_s >= kMaxSampleGapS;
  // the pots at rest: the chain within its spread for an alignment window (while learning)
  const float q = pots_trunk_rad - rest_first_pots_rad;
  const float q_min = std::fmin(rest_min_rad, q);
  const float q_max = std::fmax(rest_max_rad, q);
  if (!learn || !rest_started || q_max - q_min > p.trunk_align_pots_spread_max_rad) {
    rest_started = learn;
    rest_first_pots_rad = pots_trunk_rad;
    rest_min_rad = 0.0F;
    rest_max_rad = 0.0F;
    rest_elapsed_s = 0.0F;
  } else {
    rest_min_rad = q_min;
    rest_max_rad = q_max;
    if (rest_elapsed_s < kUnalignedSaturationS) rest_elapsed_s += dt_s;
  }
  // (time he moves is no evidence against the accelerometer: only time at rest counts)
  const bool at_rest = rest_elapsed_s >= p.trunk_align_window_s - kAlignWindowSlackS;
  if (!primed) {
    // initial alignment: only while he sits or stands, from a window of samples at rest
    if (learn && (!p.trunk_align_timeout_at_rest || at_rest) &&
        unaligned_still_s < kUnalignedSaturationS) {
      unaligned_still_s += dt_s;
    }
    if (!learn || (accel_ok && !quiet)) {
      align_samples = 0;
    } else if (accel_ok && after_gap) {
      // not consecutive with the window's samples: a new window from this one
      StartAlignment(this, accel_pitch_rad - pots_trunk_rad, pots_trunk_rad);
    } else if (accel_ok && AddAlignmentSample(this, accel_pitch_rad - pots_trunk_rad,
                                              pots_trunk_rad, since_sample_s, p)) {
      // aligned: the window's mean difference
      bias_rad = align_first_diff_rad +
                 align_sum_diff_rad / static_cast<float>(align_samples);
      primed = true;
      align_samples = 0;
    }
  } else if (accel_ok && quiet && learn) {
    // slow correction towards the accelerometer, over the time this sample stands for
    const float alpha = LowPassAlpha(since_sample_s, p.trunk_time_constant_s);
    bias_rad += alpha * ((accel_pitch_rad - pots_trunk_rad) - bias_rad);
  }
  if (accel_ok) since_sample_s = 0.0F;
  trunk_rad = pots_trunk_rad + bias_rad;
}

bool TrunkFilter::AlignmentOverdue(const Params& p) const {
  return !primed && unaligned_still_s >= p.trunk_align_timeout_s;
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
