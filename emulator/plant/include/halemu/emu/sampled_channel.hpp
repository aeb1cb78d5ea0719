// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

/// When a device samples and when its sample reaches the consumer.
namespace halemu::emu {

/// A device's timing: it samples at t = phase + k * period, and a sample taken at t is
/// available to the consumer (firmware, CAN adapter) from t + latency on.
struct SamplingParams {
  uint64_t period_us = 1000;  ///< sample period, us, >= 1
  uint64_t latency_us = 0;    ///< measurement to availability, us (conversion + transmission)
  uint64_t phase_us = 0;      ///< first sample time after reset, us (< period)
};

/// Delay line for one device's samples. `M` must have fields `t_us` (uint64_t, the sample
/// time) and `seq` (uint32_t, counts delivered samples from 1). Sized at construction, no
/// allocation afterwards.
template <typename M>
class SampledChannel {
 public:
  explicit SampledChannel(const SamplingParams& params = {})
      : params_(params),
        pending_(static_cast<std::size_t>(params.latency_us / (params.period_us ? params.period_us : 1)) +
                 2) {
    Reset();
  }
  const SamplingParams& Params() const { return params_; }
  /// Forgets every sample; the next sample is due at phase_us.
  void Reset() {
    next_sample_us_ = params_.phase_us;
    head_ = 0;
    count_ = 0;
    has_latest_ = false;
    latest_ = M{};
    delivered_ = 0;
  }
  /// True when a sample is due at or before t_us.
  bool Due(uint64_t t_us) const { return t_us >= next_sample_us_; }
  /// Stores a sample taken at t_us (stamps m.t_us) and schedules the next one. When the delay
  /// line is full (cannot happen with a steady period) the oldest pending sample is dropped.
  void Push(uint64_t t_us, M m) {
    m.t_us = t_us;
    if (count_ == pending_.size()) {
      head_ = (head_ + 1) % pending_.size();
      --count_;
    }
    pending_[(head_ + count_) % pending_.size()] = Pending{t_us + params_.latency_us, m};
    ++count_;
    const uint64_t period = params_.period_us ? params_.period_us : 1;
    while (next_sample_us_ <= t_us) next_sample_us_ += period;
  }
  /// The sample due at t_us is not taken (a dropped sample): schedules the next one only.
  void Skip(uint64_t t_us) {
    const uint64_t period = params_.period_us ? params_.period_us : 1;
    while (next_sample_us_ <= t_us) next_sample_us_ += period;
  }
  /// Moves every sample available at now_us to Latest().
  void Deliver(uint64_t now_us) {
    while (count_ > 0 && pending_[head_].available_us <= now_us) {
      latest_ = pending_[head_].sample;
      latest_.seq = ++delivered_;
      has_latest_ = true;
      head_ = (head_ + 1) % pending_.size();
      --count_;
    }
  }
  /// True once at least one sample has been delivered since Reset().
  bool HasSample() const { return has_latest_; }
  /// The newest delivered sample (value-initialised M before the first one).
  const M& Latest() const { return latest_; }

 private:
  struct Pending {
    uint64_t available_us = 0;
    M sample{};
  };
  SamplingParams params_;
  std::vector<Pending> pending_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  uint64_t next_sample_us_ = 0;
  bool has_latest_ = false;
  M latest_{};
  uint32_t delivered_ = 0;
};

}  // namespace halemu::emu
