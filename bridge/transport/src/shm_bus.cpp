// SPDX-License-Identifier: MIT
// The shared-memory bus (shm_bus.hpp): one segment, a ring per member, a robust
// process-shared lock for one bus order, and a futex per member for the wake.
#include "halemu/bridge/shm_bus.hpp"

#include <fcntl.h>
#include <linux/futex.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "internal.hpp"

namespace halemu::bridge {
namespace {

constexpr uint64_t kMagic = 0x48414c454d555348ULL;  // "HALEMUSH"
constexpr uint32_t kVersion = 1;
constexpr int64_t kLivenessSliceUs = 20000;  // a waiting receiver checks its creator this often

static_assert(std::atomic<uint32_t>::is_always_lock_free, "futex words must be lock-free");
static_assert(std::atomic<uint64_t>::is_always_lock_free, "ring indices must be lock-free");

/// One member's receive side. head: written by senders under the bus lock; tail: by the
/// member; wake_seq: the futex word (bumped once per batch); waiting: the member sleeps.
struct alignas(64) MemberRing {
  std::atomic<int32_t> pid{0};  // 0: free
  std::atomic<uint32_t> generation{0};
  alignas(64) std::atomic<uint64_t> head{0};
  std::atomic<uint64_t> dropped{0};
  alignas(64) std::atomic<uint64_t> tail{0};
  alignas(64) std::atomic<uint32_t> wake_seq{0};
  std::atomic<uint32_t> waiting{0};
  Frame slots[kShmRingFrames];
};

struct Segment {
  uint64_t magic = 0;
  uint32_t version = 0;
  int32_t creator_pid = 0;
  std::atomic<uint32_t> closed{0};
  pthread_mutex_t lock;  // robust, process-shared: the bus order
  MemberRing members[kShmMaxMembers];
};

long Futex(std::atomic<uint32_t>* word, int op, uint32_t value, const timespec* timeout) {
  return syscall(SYS_futex, reinterpret_cast<uint32_t*>(word), op, value, timeout, nullptr, 0);
}

bool ProcessGone(int32_t pid) { return pid <= 0 || (kill(pid, 0) != 0 && errno == ESRCH); }

uint64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

/// The bus lock; a holder that died leaves it consistent again (robust mutex).
class BusLock {
 public:
  explicit BusLock(pthread_mutex_t* m) : m_(m) {
    if (pthread_mutex_lock(m_) == EOWNERDEAD) pthread_mutex_consistent(m_);
  }
  ~BusLock() { pthread_mutex_unlock(m_); }
  BusLock(const BusLock&) = delete;
  BusLock& operator=(const BusLock&) = delete;

 private:
  pthread_mutex_t* m_;
};

class ShmPort final : public Port {
 public:
  ShmPort(std::string path, void* base, int slot, PortOptions options)
      : path_(std::move(path)),
        seg_(static_cast<Segment*>(base)),
        slot_(slot),
        options_(std::move(options)),
        spin_ns_(static_cast<uint64_t>(ResolveShmSpinUs(options_.shm_spin_us)) * 1000U),
        creator_is_me_(seg_->creator_pid == static_cast<int32_t>(getpid())) {}

  ~ShmPort() override {
    {
      BusLock lock(&seg_->lock);
      seg_->members[slot_].pid.store(0);
    }
    munmap(seg_, sizeof(Segment));
  }

  PortStatus SendBatch(const Frame* frames, size_t count, size_t* sent) override {
    if (seg_->closed.load() != 0) {
      *sent = 0;
      last_error_ = Name() + ": the bus was closed by its creator";
      return PortStatus::kClosed;
    }
    return detail::SendInChunks(*this, frames, count, count, options_.fd,
                                "FD frame on a port opened with options.fd = false", &last_error_,
                                sent, [this](const Frame* chunk, size_t n, size_t* done) {
                                  Put(chunk, n);
                                  *done = n;
                                  return PortStatus::kOk;
                                });
  }

  PortStatus ReceiveBatch(Frame* frames, size_t max, size_t* received,
                          int64_t timeout_us) override {
    *received = 0;
    if (max == 0) return PortStatus::kOk;
    MemberRing& me = seg_->members[slot_];
    const uint64_t start_ns = MonotonicNs();
    const uint64_t limit_ns =
        timeout_us < 0 ? UINT64_MAX : start_ns + static_cast<uint64_t>(timeout_us) * 1000U;
    for (;;) {
      if (Take(frames, max, received)) return PortStatus::kOk;
      // spin while a core is free: the frame is usually a few us away
      const uint64_t spin_until = std::min(limit_ns, start_ns + spin_ns_);
      while (spin_ns_ > 0 && MonotonicNs() < spin_until) {
        if (me.head.load(std::memory_order_acquire) != me.tail.load(std::memory_order_relaxed)) {
          break;
        }
        CpuRelax();
      }
      if (Take(frames, max, received)) return PortStatus::kOk;
      if (seg_->closed.load() != 0 || CreatorGone()) {
        last_error_ = Name() + ": the bus's creator closed it or ended";
        return PortStatus::kClosed;
      }
      const uint64_t now = MonotonicNs();
      if (now >= limit_ns) return PortStatus::kTimeout;
      // sleep on the futex: announce it, then look once more (a frame put in between wakes
      // nobody: the sender saw waiting == 0 only if its head was already visible here)
      const uint32_t seq = me.wake_seq.load();
      me.waiting.store(1);
      if (me.head.load() != me.tail.load(std::memory_order_relaxed)) {
        me.waiting.store(0);
        continue;
      }
      const uint64_t slice_ns = std::min<uint64_t>(limit_ns - now, kLivenessSliceUs * 1000U);
      timespec ts{};
      ts.tv_sec = static_cast<time_t>(slice_ns / 1000000000ULL);
      ts.tv_nsec = static_cast<long>(slice_ns % 1000000000ULL);
      const long r = Futex(&me.wake_seq, FUTEX_WAIT, seq, &ts);
      me.waiting.store(0);
      if (r != 0 && errno == EINTR) {
        // a signal: let the caller look at it (as a socket's poll would)
        return Take(frames, max, received) ? PortStatus::kOk : PortStatus::kTimeout;
      }
    }
  }

  PortStatus SetFilters(const std::vector<Filter>& filters) override {
    filters_ = filters;
    return PortStatus::kOk;
  }
  std::string Name() const override { return "shm:" + path_; }
  bool SupportsFd() const override { return options_.fd; }
  bool CanSendErrorFrames() const override { return true; }
  uint64_t DroppedCount() const override {
    return seg_->members[slot_].dropped.load(std::memory_order_relaxed);
  }

 private:
  // frames[0..n) into every other member's ring, in one bus order; one wake per sleeper
  void Put(const Frame* frames, size_t n) {
    bool touched[kShmMaxMembers] = {};
    {
      BusLock lock(&seg_->lock);
      const uint64_t t_us = detail::RealtimeUs();
      for (int m = 0; m < kShmMaxMembers; ++m) {
        MemberRing& r = seg_->members[m];
        if (m == slot_ || r.pid.load(std::memory_order_relaxed) == 0) continue;
        uint64_t head = r.head.load(std::memory_order_relaxed);
        const uint64_t tail = r.tail.load(std::memory_order_acquire);
        for (size_t i = 0; i < n; ++i) {
          if (head - tail >= static_cast<uint64_t>(kShmRingFrames)) {
            r.dropped.fetch_add(1, std::memory_order_relaxed);
            continue;
          }
          Frame& slot = r.slots[head % kShmRingFrames];
          slot = frames[i];
          slot.t_us = t_us;
          ++head;
        }
        r.head.store(head);  // seq_cst: ordered before the load of `waiting` below
        touched[m] = true;
      }
    }
    for (int m = 0; m < kShmMaxMembers; ++m) {
      if (!touched[m]) continue;
      MemberRing& r = seg_->members[m];
      r.wake_seq.fetch_add(1);
      if (r.waiting.load() != 0) Futex(&r.wake_seq, FUTEX_WAKE, 1, nullptr);
    }
  }

  // what is in our ring, through our receive rule; true if anything was taken
  bool Take(Frame* frames, size_t max, size_t* received) {
    MemberRing& me = seg_->members[slot_];
    uint64_t tail = me.tail.load(std::memory_order_relaxed);
    const uint64_t head = me.head.load(std::memory_order_acquire);
    while (tail != head && *received < max) {
      const Frame& f = me.slots[tail % kShmRingFrames];
      if (detail::Accepts(options_, filters_, f)) frames[(*received)++] = f;
      ++tail;
    }
    me.tail.store(tail, std::memory_order_release);
    return *received > 0;
  }

  // Whether the bus's creator has ended. kill(pid, 0) is a system call (2-5 us on this
  // paravirtualised guest) and a lockstep receiver finds its ring empty two or three times a
  // period (the last poll of a drain, the wait for the peer), so it is made at most once per
  // liveness slice: an ended creator is seen within ~2 slices, as a sleeping receiver wakes
  // once a slice. The creator itself never asks (closing the bus is its own act).
  bool CreatorGone() {
    if (creator_is_me_) return false;
    if (creator_gone_) return true;
    const uint64_t now = MonotonicNs();
    if (checked_ns_ != 0 && now - checked_ns_ < static_cast<uint64_t>(kLivenessSliceUs) * 1000U) {
      return false;
    }
    checked_ns_ = now;
    creator_gone_ = ProcessGone(seg_->creator_pid);
    return creator_gone_;
  }

  std::string path_;
  Segment* seg_;
  int slot_;
  PortOptions options_;
  uint64_t spin_ns_;
  bool creator_is_me_;
  bool creator_gone_ = false;
  uint64_t checked_ns_ = 0;  // when CreatorGone last asked the kernel, monotonic ns
  std::vector<Filter> filters_;
};

void* MapSegment(int fd, std::string* error) {
  void* base = mmap(nullptr, sizeof(Segment), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (base == MAP_FAILED) {
    *error = std::string("mmap: ") + std::strerror(errno);
    return nullptr;
  }
  return base;
}

}  // namespace

std::unique_ptr<ShmBus> ShmBus::Create(const std::string& name, std::string* error) {
  const int fd = memfd_create(("halemu-bus-" + name).c_str(), MFD_CLOEXEC);
  if (fd < 0) {
    *error = std::string("memfd_create: ") + std::strerror(errno);
    return nullptr;
  }
  if (ftruncate(fd, static_cast<off_t>(sizeof(Segment))) != 0) {
    *error = std::string("ftruncate: ") + std::strerror(errno);
    close(fd);
    return nullptr;
  }
  void* base = MapSegment(fd, error);
  if (base == nullptr) {
    close(fd);
    return nullptr;
  }
  Segment* seg = new (base) Segment();
  pthread_mutexattr_t attr;
  pthread_mutexattr_init(&attr);
  pthread_mutexattr_setpshared(&attr, PTHREAD_PROCESS_SHARED);
  pthread_mutexattr_setrobust(&attr, PTHREAD_MUTEX_ROBUST);
  pthread_mutex_init(&seg->lock, &attr);
  pthread_mutexattr_destroy(&attr);
  seg->creator_pid = static_cast<int32_t>(getpid());
  seg->version = kVersion;
  std::atomic_thread_fence(std::memory_order_seq_cst);
  seg->magic = kMagic;
  return std::unique_ptr<ShmBus>(new ShmBus(fd, base));
}

ShmBus::ShmBus(int fd, void* base) : fd_(fd), base_(base) {}

ShmBus::~ShmBus() {
  Segment* seg = static_cast<Segment*>(base_);
  seg->closed.store(1);
  // wake every sleeper so it sees the bus closed now, not at its next liveness check
  for (auto& m : seg->members) {
    m.wake_seq.fetch_add(1);
    Futex(&m.wake_seq, FUTEX_WAKE, INT32_MAX, nullptr);
  }
  munmap(base_, sizeof(Segment));
  close(fd_);
}

int ShmBus::Members() const {
  const Segment* seg = static_cast<const Segment*>(base_);
  int n = 0;
  for (const auto& m : seg->members) n += m.pid.load() != 0 ? 1 : 0;
  return n;
}

std::string ShmBus::Interface() const {
  return "shm:/proc/" + std::to_string(getpid()) + "/fd/" + std::to_string(fd_);
}

namespace detail {

std::unique_ptr<Port> OpenShm(const std::string& path, const PortOptions& options,
                              std::string* error) {
  const int fd = open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    *error = "shm:" + path + ": " + std::strerror(errno);
    return nullptr;
  }
  const off_t size = lseek(fd, 0, SEEK_END);
  if (size < static_cast<off_t>(sizeof(Segment))) {
    *error = "shm:" + path + ": not a halemu shared-memory bus (too small)";
    close(fd);
    return nullptr;
  }
  void* base = MapSegment(fd, error);
  close(fd);  // the mapping keeps the segment
  if (base == nullptr) {
    *error = "shm:" + path + ": " + *error;
    return nullptr;
  }
  Segment* seg = static_cast<Segment*>(base);
  if (seg->magic != kMagic || seg->version != kVersion) {
    *error = "shm:" + path + ": not a halemu shared-memory bus (version " +
             std::to_string(kVersion) + ")";
    munmap(base, sizeof(Segment));
    return nullptr;
  }
  if (seg->closed.load() != 0) {
    *error = "shm:" + path + ": the bus was closed by its creator";
    munmap(base, sizeof(Segment));
    return nullptr;
  }
  // a free member slot (or one whose process has ended)
  int slot = -1;
  {
    BusLock lock(&seg->lock);
    for (int m = 0; m < kShmMaxMembers && slot < 0; ++m) {
      const int32_t pid = seg->members[m].pid.load();
      if (pid == 0 || (pid != getpid() && ProcessGone(pid))) slot = m;
    }
    if (slot >= 0) {
      MemberRing& r = seg->members[slot];
      r.tail.store(r.head.load());
      r.dropped.store(0);
      r.waiting.store(0);
      r.generation.fetch_add(1);
      r.pid.store(static_cast<int32_t>(getpid()));
    }
  }
  if (slot < 0) {
    *error = "shm:" + path + ": the bus has its " + std::to_string(kShmMaxMembers) +
             " members already";
    munmap(base, sizeof(Segment));
    return nullptr;
  }
  return std::make_unique<ShmPort>(path, base, slot, options);
}

}  // namespace detail
// (how halemu tells the firmware, whose command line it does not extend: the environment)
int ResolveShmSpinUs(int requested) {
  if (requested >= 0) return requested;
  const char* env = std::getenv("HALEMU_SHM_SPIN_US");
  if (env != nullptr && *env != '\0') return std::max(0, std::atoi(env));
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0 || CPU_COUNT(&set) < 2) return 0;
  double load = 0.0;
  if (getloadavg(&load, 1) != 1) return 0;
  return load + 1.0 <= static_cast<double>(CPU_COUNT(&set)) ? kShmDefaultSpinUs : 0;
}

}  // namespace halemu::bridge
