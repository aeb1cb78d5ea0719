// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/fw/params.hpp"
#include "halemu/fw/types.hpp"

/// Sensor processing: pot decoding, COP from the FRF pads (11)-(12), trunk pitch from the
/// accelerometer, first-order filters. Pure functions and small filter states.
namespace halemu::fw {

/// Joint angle from pot counts: (counts - offset) * scale, rad.
float DecodePot(uint16_t counts, float offset_counts, float scale_rad_per_count);

/// Centre of pressure of the FRF pads.
struct CopEstimate {
  std::array<float, kNumSides> foot_cop_m{};   ///< (11) per foot, m (0 when unloaded)
  std::array<float, kNumSides> foot_load_N{};  ///< FRF sum per foot, N
  float x_cop_m = 0.0F;      ///< (12) system COP, m from the ankle axis
  float total_N = 0.0F;      ///< FRF sum of both feet, N
  float cop_pct = 0.0F;      ///< (x_cop - x_heel) / (x_toe - x_heel) x 100, % (mean of feet)
  bool valid = false;        ///< total_N >= min_load_N
};

/// (11)-(12): per-foot and system COP from the six pad forces (index side * 3 + pad) at
/// `pad_x_m` (same indexing). A foot below 1 N contributes nothing; the system COP is valid
/// when the total is at least `min_load_N`.
CopEstimate ComputeCop(const std::array<float, kNumSides * kPadsPerShoe>& frf_N,
                       const std::array<float, kNumSides * kPadsPerShoe>& pad_x_m,
                       float min_load_N);

/// Trunk pitch from a specific-force sample at rest: atan2(-f_x, f_z), rad (forward +).
float AccelPitch(const std::array<float, 3>& specific_force_mps2);

/// First-order low-pass smoothing factor for a step `dt_s` and time constant `tau_s`:
/// y += alpha (x - y), alpha = dt / (tau + dt).
float LowPassAlpha(float dt_s, float tau_s);

/// Time constant of a first-order low-pass with corner `cutoff_Hz`: 1 / (2 pi f).
float TimeConstantFromCutoff(float cutoff_Hz);

/// Filtered derivative: the difference quotient passed through a first-order low-pass.
struct FilteredDerivative {
  float last_value = 0.0F;   ///< previous input
  float derivative = 0.0F;   ///< filtered derivative, input units per s
  bool primed = false;       ///< a previous input exists
  /// Adds a sample `x` taken `dt_s` after the previous one; returns the derivative.
  float Update(float x, float dt_s, float tau_s);
  /// Forgets the history (next Update only primes).
  void Reset();
};

/// Complementary trunk-pitch filter. The pot chain phi3 = ankle - knee + hip (foot flat)
/// gives the fast part, the accelerometer pitch the slow part:
/// bias += alpha (phi_accel - phi_pots), trunk = phi_pots + bias. The bias absorbs a foot
/// tilt and the accelerometer's mounting; it is frozen while | |f| - g | exceeds the gate,
/// so the suit's own accelerations do not pull it.
/// The bias learns once per accelerometer sample with the time elapsed since the previous
/// sample (the accelerometer reports at 500 Hz, the loop runs at 1 kHz), so its time
/// constant is trunk_time_constant_s whatever the sample rate.
///
/// Initial alignment (priming): the bias starts from the mean of (phi_accel - phi_pots) over
/// trunk_align_window_s of consecutive samples taken at rest, i.e. each within the magnitude
/// gate, while learning is allowed (phases 0 and 2), with the difference varying by at most
/// trunk_align_spread_max_rad and the pot chain by at most trunk_align_pots_spread_max_rad
/// over the window. A sample that breaks one of these restarts the window from itself (a
/// gate failure or a transfer phase empties it, a sample after more than 50 ms without one
/// starts a new one).
/// A single quiet-looking sample taken while the body still moves (the accelerometer
/// swings through g on its way) can therefore not set the bias. Until primed the bias is 0
/// (trunk = pot chain) and the accelerometer is not compared with the pots.
struct TrunkFilter {
  float bias_rad = 0.0F;   ///< low-passed (accel - pots) difference, rad
  float trunk_rad = 0.0F;  ///< fused trunk pitch, rad
  bool primed = false;     ///< initial alignment done (bias valid)
  float since_sample_s = 0.0F;  ///< time since the last accelerometer sample, s (capped)
  /// Time spent unprimed while learning was allowed (sitting or standing), s (saturating);
  /// see AlignmentOverdue.
  float unaligned_still_s = 0.0F;
  // the pots at rest (trunk_align_timeout_at_rest): the pot chain's span since rest_first,
  // relative to it, and how long it has stayed within trunk_align_pots_spread_max_rad
  bool rest_started = false;        ///< a rest window is open
  float rest_first_pots_rad = 0.0F; ///< pot chain when it opened, rad
  float rest_min_rad = 0.0F;        ///< min of (pots - rest_first), rad
  float rest_max_rad = 0.0F;        ///< max of (pots - rest_first), rad
  float rest_elapsed_s = 0.0F;      ///< time the chain has stayed within the spread, s
  // alignment window (running sums only, no buffer); values relative to its first sample
  uint32_t align_samples = 0;       ///< samples in the window (0: empty)
  float align_elapsed_s = 0.0F;     ///< time from the window's first sample to its last, s
  float align_first_diff_rad = 0.0F;   ///< (accel - pots) of the first sample, rad
  float align_first_pots_rad = 0.0F;   ///< pot chain of the first sample, rad
  float align_sum_diff_rad = 0.0F;     ///< sum of (diff - first diff), rad
  float align_diff_min_rad = 0.0F;     ///< min of (diff - first diff), rad
  float align_diff_max_rad = 0.0F;     ///< max of (diff - first diff), rad
  float align_pots_min_rad = 0.0F;     ///< min of (pots - first pots), rad
  float align_pots_max_rad = 0.0F;     ///< max of (pots - first pots), rad
  /// One update per control period of `dt_s`. `accel_ok`: a valid fresh accelerometer
  /// sample arrived this period (and the pots are valid); `learn`: the bias may adapt and
  /// the alignment may run (the controller allows it only while seated or standing still).
  void Update(float pots_trunk_rad, float accel_pitch_rad, float accel_norm_mps2, bool accel_ok,
              bool learn, float dt_s, const Params& params);
  /// True when the alignment has not completed within trunk_align_timeout_s of time in
  /// which it was allowed (no window at rest was found: a shaking or noisy accelerometer,
  /// pots and accelerometer that never agree for a window, or no samples at all); with
  /// trunk_align_timeout_at_rest only the time in which the pots were at rest counts (the
  /// pot chain within trunk_align_pots_spread_max_rad for trunk_align_window_s).
  bool AlignmentOverdue(const Params& params) const;
};

/// Time a boolean condition has held; fires after a debounce time.
struct Debouncer {
  uint32_t held_us = 0;  ///< time the condition has been continuously true, us
  /// Adds one period: returns true when `condition` has held for at least `debounce_us`.
  bool Update(bool condition, uint32_t dt_us, uint32_t debounce_us);
};

/// Debounce of a condition judged on a device's samples, for a device slower than the loop
/// (shoes and accelerometer report every second period): between samples the verdict of
/// the last sample stands, so the debounce counts time, not periods with a sample. A
/// period without a sample neither restarts nor skips the debounce.
struct SampleDebouncer {
  Debouncer time;            ///< time the last samples' verdict has been continuously bad
  bool last_bad = false;     ///< verdict of the last judged sample
  /// Adds one period of `dt_us`. `sample`: a sample was judged this period and `bad` is its
  /// verdict; otherwise `bad` is ignored and the last verdict persists. Returns true when
  /// the verdict has been bad for at least `debounce_us`.
  bool Update(bool sample, bool bad, uint32_t dt_us, uint32_t debounce_us);
  /// Forgets the last verdict (the device timed out: its timeout fault takes over).
  void Forget();
};

/// Rejected frames of one node among its last frames (an AUTOSAR-E2E-style window): counts
/// frames, not control periods, so a node reporting every second period is judged on the
/// same frames as one reporting every period, and a rejection pattern that alternates with
/// good frames (reorder, stale replay, intermittent corruption) is still seen.
struct FrameWindow {
  uint16_t history = 0;  ///< bit i: the i-th last frame was rejected (bit 0 newest)
  uint16_t frames = 0;   ///< frames seen, saturating at 16
  /// Adds one period: `frame` when the node delivered a frame this period (accepted or
  /// rejected), `rejected` when one was rejected. Returns true when at least `limit` of the
  /// last `window` frames (1..16) were rejected.
  bool Update(bool frame, bool rejected, uint32_t window, uint32_t limit);
  /// Rejected frames among the last `window` (1..16).
  uint32_t Rejected(uint32_t window) const;
};

}  // namespace halemu::fw
