// SPDX-License-Identifier: MIT
// Heap allocations in the firmware's steady state: none in the core's Step after Init (over a
// whole sit -> stand -> sit cycle), and none in hal-firmware's period loop (port adapter,
// collector, Step, scheduler) once it runs. This binary replaces malloc / calloc / realloc /
// aligned allocation and operator new, and counts them while `g_counting` is set.
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <malloc.h>
#include <new>
#include <string>
#include <vector>

#include "halemu/bridge/port.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/fw/controller.hpp"
#include "halemu/fw/platform/period_loop.hpp"
#include "step_cycle.hpp"

// ---- the counting allocator (glibc's own functions underneath) ----

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  Count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) {
  Count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  Count();
  return __libc_realloc(p, n);
}
void* memalign(size_t alignment, size_t n) {
  Count();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(size_t alignment, size_t n) {
  Count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, size_t alignment, size_t n) {
  Count();
  *out = __libc_memalign(alignment, n);
  return *out != nullptr ? 0 : ENOMEM;
}
void free(void* p) { __libc_free(p); }
}

void* operator new(size_t n) {
  Count();
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](size_t n) { return operator new(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept {
  Count();
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new[](size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }

namespace halemu::fw {
namespace {

namespace br = halemu::bridge;

/// Counts allocations in its scope.
class CountAllocations {
 public:
  CountAllocations() {
    g_allocations.store(0);
    g_counting.store(true);
  }
  ~CountAllocations() { g_counting.store(false); }
  long Count() const { return g_allocations.load(); }
};

TEST(AllocationCounter, SeesNewMallocAndStandardContainers) {
  // the counter itself works, so a zero below means zero
  long counted = 0;
  {
    CountAllocations c;
    std::vector<int> v(100);
    void* p = std::malloc(32);
    std::free(p);
    std::string s(200, 'x');
    counted = c.Count();
    EXPECT_EQ(v.size() + s.size(), 300U);
  }
  EXPECT_EQ(counted, 3);
}

TEST(FirmwareCoreAllocations, StepAllocatesNothingAfterInitOverAWholeCycle) {
  // GIVEN the inputs of a whole cycle (every phase) and an initialised state
  const Params params = DefaultParams();
  const test::RecordedCycle cycle = test::RecordCycle(params);
  for (int phase = 0; phase < 5; ++phase) {
    EXPECT_GT(cycle.periods_in_phase[phase], 0) << "the cycle never reached phase " << phase;
  }
  State state;
  ASSERT_EQ(Init(params, &state).status, ParamStatus::kOk);
  // WHEN Step runs every period of it
  long counted = -1;
  uint32_t phases_seen = 0;
  {
    CountAllocations c;
    for (const Inputs& in : cycle.inputs) {
      const Outputs out = Step(params, in, &state);
      phases_seen |= 1U << static_cast<int>(out.telemetry.phase);
    }
    counted = c.Count();
  }
  // THEN no allocation at all, in every phase
  EXPECT_EQ(counted, 0) << "over " << cycle.inputs.size() << " periods";
  EXPECT_EQ(phases_seen, 0x1FU);
}

// ---- hal-firmware's loop against an in-memory emulator ----

/// A port that plays the emulator in lockstep without any I/O: on each receive it hands out
/// the next period's SYNC and measurement frames once the previous period was answered with
/// both torque commands; it counts allocations from period `count_from` to `stop_at`, then
/// requests the stop. Allocates nothing itself after construction.
class LockstepFakePort final : public br::Port {
 public:
  LockstepFakePort(uint64_t count_from, uint64_t stop_at, volatile std::sig_atomic_t* stop)
      : count_from_(count_from), stop_at_(stop_at), stop_(stop) {}

  br::PortStatus Send(const br::Frame& frame) override {
    size_t sent = 0;
    return SendBatch(&frame, 1, &sent);
  }
  br::PortStatus SendBatch(const br::Frame* frames, size_t count, size_t* sent) override {
    for (size_t i = 0; i < count; ++i) {
      if (frames[i].id == br::kTorqueCommandBaseId) got_left_ = true;
      if (frames[i].id == br::kTorqueCommandBaseId + 1) got_right_ = true;
    }
    *sent = count;
    if (awaiting_ && got_left_ && got_right_) {
      awaiting_ = false;
      ++answered_;
    }
    return br::PortStatus::kOk;
  }
  br::PortStatus Receive(br::Frame* frame, int64_t timeout_us) override {
    size_t got = 0;
    return ReceiveBatch(frame, 1, &got, timeout_us);
  }
  br::PortStatus ReceiveBatch(br::Frame* frames, size_t max, size_t* received,
                              int64_t /*timeout_us*/) override {
    *received = 0;
    if (awaiting_ || *stop_ != 0) return br::PortStatus::kTimeout;
    // steady state begins / ends between two periods
    if (period_ == count_from_) {
      g_allocations.store(0);
      g_counting.store(true);
    }
    if (period_ == stop_at_) {
      g_counting.store(false);
      counted_ = g_allocations.load();
      *stop_ = 1;
      return br::PortStatus::kTimeout;
    }
    size_t n = 0;
    BuildPeriod(frames, max, &n);
    *received = n;
    awaiting_ = true;
    got_left_ = got_right_ = false;
    ++period_;
    return br::PortStatus::kOk;
  }
  br::PortStatus SetFilters(const std::vector<br::Filter>&) override { return br::PortStatus::kOk; }
  std::string Name() const override { return "fake:lockstep"; }
  bool SupportsFd() const override { return true; }
  bool CanSendErrorFrames() const override { return false; }
  uint64_t DroppedCount() const override { return 0; }

  long counted() const { return counted_; }
  uint64_t answered() const { return answered_; }

 private:
  // SYNC n, the six power units, on even n the shoes and the accelerometer, the e-stop
  // panel every 10th period: valid frames (E2E, +1 alive counters) of a seated wearer
  void BuildPeriod(br::Frame* frames, size_t max, size_t* n) {
    const br::BusProfile profile = br::DefaultBusProfile();
    const auto counter = static_cast<uint8_t>(period_ + 1U);
    br::Payload p;
    auto add = [&] {
      if (*n < max) frames[(*n)++] = br::ToFrame(p, profile);
    };
    br::Sync sync;
    sync.counter = counter;
    if (br::PackSync(sync, &p) == br::PackStatus::kOk) add();
    if (period_ % 10 == 0) {
      br::EstopStatus e;
      e.alive_counter = static_cast<uint8_t>(estop_alive_++ & 0xFU);
      if (br::PackEstop(e, &p) == br::PackStatus::kOk) add();
    }
    for (int i = 0; i < 6; ++i) {
      br::PowerUnitStatus s;
      // hip 90, knee 90, ankle 0 deg (counts = 2048 + theta / 1.449e-3)
      s.pot_counts = static_cast<uint16_t>(i % 3 == 2 ? 2048 : 3132);
      s.alive_counter = static_cast<uint8_t>(pu_alive_ & 0xFU);
      if (br::PackPowerUnitStatus(i, s, &p) == br::PackStatus::kOk) add();
    }
    ++pu_alive_;
    if (counter % 2 == 0) {
      for (int side = 0; side < 2; ++side) {
        br::ShoeFrf f;
        f.frf_N[0] = 10.0F;
        f.frf_N[1] = 40.0F;
        f.frf_N[2] = 30.0F;
        f.airbag_kg = 8.0F;
        f.alive_counter = static_cast<uint8_t>(slow_alive_ & 0xFU);
        if (br::PackShoeFrf(side, f, &p) == br::PackStatus::kOk) add();
      }
      br::Accelerometer a;
      a.alive_counter = static_cast<uint8_t>(slow_alive_ & 0xFU);
      if (br::PackAccelerometer(a, &p) == br::PackStatus::kOk) add();
      ++slow_alive_;
    }
  }

  uint64_t count_from_, stop_at_;
  volatile std::sig_atomic_t* stop_;
  uint64_t period_ = 0, answered_ = 0;
  bool awaiting_ = false, got_left_ = false, got_right_ = false;
  unsigned estop_alive_ = 0, pu_alive_ = 0, slow_alive_ = 0;
  long counted_ = -1;
};

TEST(FirmwareLoopAllocations, SteadyStateLockstepLoopAllocatesNothing) {
  // GIVEN hal-firmware's loop in lockstep against a fake emulator, logging errors only
  volatile std::sig_atomic_t stop = 0;
  LockstepFakePort port(/*count_from=*/500, /*stop_at=*/3000, &stop);
  LoopOptions options;
  options.sync = SyncMode::kExternal;
  options.collect_us = DefaultCollectUs(SyncMode::kExternal, options.period_us);
  options.watchdog_us = 0;
  options.log_level = LogLevel::kError;
  // WHEN it runs 3000 periods (telemetry, heartbeats and e-stop frames included)
  const int rc = RunPeriodLoop(&port, DefaultParams(), options, &stop);
  // THEN it answered every period and allocated nothing from period 500 to 3000
  EXPECT_EQ(rc, kExitStopped);
  EXPECT_EQ(port.answered(), 3000U);
  EXPECT_EQ(port.counted(), 0);
}

}  // namespace
}  // namespace halemu::fw
