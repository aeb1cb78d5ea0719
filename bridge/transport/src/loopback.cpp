// SPDX-License-Identifier: MIT
// In-process bus for tests: ports of one named bus see each other's frames, with the same
// rules as the other transports (not their own frames, filters, FD, error frames).
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>

#include "internal.hpp"

namespace halemu::bridge::detail {
namespace {

class LoopbackPort;

class LoopbackBus {
 public:
  // the bus of this name, created on first use, gone with its last port
  static std::shared_ptr<LoopbackBus> Named(const std::string& name) {
    static std::mutex registry_mutex;
    static std::map<std::string, std::weak_ptr<LoopbackBus>> registry;
    const std::lock_guard<std::mutex> lock(registry_mutex);
    std::shared_ptr<LoopbackBus> bus = registry[name].lock();
    if (!bus) {
      bus = std::make_shared<LoopbackBus>();
      registry[name] = bus;
    }
    return bus;
  }

  void Join(LoopbackPort* port) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ports_.push_back(port);
  }
  void Leave(LoopbackPort* port) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ports_.erase(std::remove(ports_.begin(), ports_.end(), port), ports_.end());
  }
  // one bus order: the bus lock is held while a frame reaches every other port
  void Broadcast(const LoopbackPort* from, Frame frame);

 private:
  std::mutex mutex_;
  std::vector<LoopbackPort*> ports_;
};

class LoopbackPort final : public Port {
 public:
  LoopbackPort(std::string name, PortOptions options)
      : name_(std::move(name)), options_(std::move(options)), bus_(LoopbackBus::Named(name_)) {
    bus_->Join(this);
  }
  ~LoopbackPort() override { bus_->Leave(this); }

  PortStatus SendBatch(const Frame* frames, size_t count, size_t* sent) override {
    return SendInChunks(*this, frames, count, count, options_.fd,
                        "FD frame on a port opened with options.fd = false", &last_error_, sent,
                        [this](const Frame* chunk, size_t n, size_t* done) {
                          for (*done = 0; *done < n; ++*done) bus_->Broadcast(this, chunk[*done]);
                          return PortStatus::kOk;
                        });
  }

  PortStatus ReceiveBatch(Frame* frames, size_t max, size_t* received,
                          int64_t timeout_us) override {
    *received = 0;
    if (max == 0) return PortStatus::kOk;
    std::unique_lock<std::mutex> lock(mutex_);
    auto ready = [this] { return !queue_.empty(); };
    if (timeout_us < 0) {
      cv_.wait(lock, ready);
    } else if (!cv_.wait_for(lock, std::chrono::microseconds(timeout_us), ready)) {
      return PortStatus::kTimeout;
    }
    while (*received < max && !queue_.empty()) {
      frames[(*received)++] = queue_.front();
      queue_.pop_front();
    }
    return PortStatus::kOk;
  }

  PortStatus SetFilters(const std::vector<Filter>& filters) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    filters_ = filters;
    return PortStatus::kOk;
  }

  std::string Name() const override { return "loopback:" + name_; }
  bool SupportsFd() const override { return options_.fd; }
  bool CanSendErrorFrames() const override { return true; }
  uint64_t DroppedCount() const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

  // called by the bus with the bus lock held
  void Deliver(const Frame& frame) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!Accepts(options_, filters_, frame)) return;
    if (queue_.size() >= kCapacity) {
      ++dropped_;
      return;
    }
    queue_.push_back(frame);
    cv_.notify_one();
  }

 private:
  static constexpr size_t kCapacity = 65536;
  std::string name_;
  PortOptions options_;
  std::shared_ptr<LoopbackBus> bus_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Frame> queue_;
  std::vector<Filter> filters_;
  uint64_t dropped_ = 0;
};

void LoopbackBus::Broadcast(const LoopbackPort* from, Frame frame) {
  const std::lock_guard<std::mutex> lock(mutex_);
  frame.t_us = RealtimeUs();
  for (LoopbackPort* port : ports_) {
    if (port != from) port->Deliver(frame);
  }
}

}  // namespace

std::unique_ptr<Port> OpenLoopback(const std::string& name, const PortOptions& options) {
  return std::make_unique<LoopbackPort>(name, options);
}

}  // namespace halemu::bridge::detail
