// SPDX-License-Identifier: MIT
// The hand-over floor of a lockstep on one CPU (docs/performance.md, session 10): two
// processes (or two threads) pinned to the same CPU pass a turn back and forth through shared
// memory, with the shared-memory bus's wake protocol (bridge/transport/src/shm_bus.cpp: a
// futex word bumped per hand-over, a `waiting` flag, FUTEX_WAKE only to a sleeper) or with
// sched_yield to a runnable peer; optionally each side touches a working set or busy-waits
// after each hand-over (the period's work). Prints the CPU and wall time per round trip.
//   handoff_bench [--threads] [--yield] [--touch-kb N] [--work-us A,B] [--round-trips N]
//                 [--cpu C]
// Figures, not assertions: on a loaded machine the wall time is the other users' load.
#include <linux/futex.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

namespace {

struct Shared {
  alignas(64) std::atomic<uint32_t> turn{0};
  alignas(64) std::atomic<uint32_t> wake_seq[2];
  std::atomic<uint32_t> waiting[2];
};

struct Config {
  bool threads = false;
  bool yield = false;
  size_t touch_bytes = 0;
  long work_us[2] = {0, 0};
  long round_trips = 50000;
  int cpu = -1;  // -1: the CPU the bench starts on
};

Config g_config;
Shared* g_shared = nullptr;

long Futex(std::atomic<uint32_t>* word, int op, uint32_t value) {
  return syscall(SYS_futex, reinterpret_cast<uint32_t*>(word), op, value, nullptr, nullptr, 0);
}

uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

void BusyUs(long us) {
  if (us <= 0) return;
  const uint64_t until = NowNs() + static_cast<uint64_t>(us) * 1000U;
  while (NowNs() < until) {
  }
}

// one side of the ping-pong: wait for our turn, do the work, give the turn over
void Side(int me, volatile char* memory) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(g_config.cpu, &set);
  sched_setaffinity(0, sizeof set, &set);
  Shared* s = g_shared;
  const int peer = 1 - me;
  for (long i = 0; i < g_config.round_trips; ++i) {
    while (s->turn.load() != static_cast<uint32_t>(me)) {
      if (g_config.yield) {
        sched_yield();
        continue;
      }
      // announce the sleep, look once more, sleep (as ShmPort::ReceiveBatch)
      const uint32_t seq = s->wake_seq[me].load();
      s->waiting[me].store(1);
      if (s->turn.load() == static_cast<uint32_t>(me)) {
        s->waiting[me].store(0);
        break;
      }
      Futex(&s->wake_seq[me], FUTEX_WAIT, seq);
      s->waiting[me].store(0);
    }
    for (size_t b = 0; b < g_config.touch_bytes; b += 4096) memory[b] = static_cast<char>(i);
    BusyUs(g_config.work_us[me]);
    s->turn.store(static_cast<uint32_t>(peer));
    if (!g_config.yield) {
      s->wake_seq[peer].fetch_add(1);
      if (s->waiting[peer].load() != 0) Futex(&s->wake_seq[peer], FUTEX_WAKE, 1);
    }
  }
}

volatile char* g_memory[2] = {nullptr, nullptr};

void* ThreadSide(void*) {
  Side(1, g_memory[1]);
  return nullptr;
}

double Seconds(const timeval& t) {
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
}

bool Parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--threads") {
      g_config.threads = true;
    } else if (a == "--yield") {
      g_config.yield = true;
    } else if (a == "--touch-kb" && has_value) {
      g_config.touch_bytes = static_cast<size_t>(std::atol(argv[++i])) * 1024U;
    } else if (a == "--work-us" && has_value) {
      if (std::sscanf(argv[++i], "%ld,%ld", &g_config.work_us[0], &g_config.work_us[1]) != 2) {
        return false;
      }
    } else if (a == "--round-trips" && has_value) {
      g_config.round_trips = std::atol(argv[++i]);
    } else if (a == "--cpu" && has_value) {
      g_config.cpu = std::atoi(argv[++i]);
    } else {
      return false;
    }
  }
  return g_config.round_trips > 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (!Parse(argc, argv)) {
    std::fprintf(stderr,
                 "usage: handoff_bench [--threads] [--yield] [--touch-kb N] [--work-us A,B] "
                 "[--round-trips N (> 0)] [--cpu C]\n");
    return 2;
  }
  if (g_config.cpu < 0) g_config.cpu = sched_getcpu();
  void* base = mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS,
                    -1, 0);
  if (base == MAP_FAILED) {
    std::perror("mmap");
    return 1;
  }
  g_shared = new (base) Shared();
  std::vector<char> memory[2];
  for (int i = 0; i < 2; ++i) {
    memory[i].assign(g_config.touch_bytes + 4096, 0);
    g_memory[i] = memory[i].data();
  }
  const uint64_t t0 = NowNs();
  if (g_config.threads) {
    pthread_t t;
    pthread_create(&t, nullptr, ThreadSide, nullptr);
    Side(0, g_memory[0]);
    pthread_join(t, nullptr);
  } else {
    const pid_t child = fork();
    if (child == 0) {
      Side(1, g_memory[1]);
      _exit(0);
    }
    Side(0, g_memory[0]);
    waitpid(child, nullptr, 0);
  }
  const uint64_t t1 = NowNs();
  rusage self{};
  rusage children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  const double n = static_cast<double>(g_config.round_trips);
  const double cpu = Seconds(self.ru_utime) + Seconds(self.ru_stime) +
                     Seconds(children.ru_utime) + Seconds(children.ru_stime);
  const double sys = Seconds(self.ru_stime) + Seconds(children.ru_stime);
  std::printf(
      "%s, %s hand-over, CPU %d, touch %zu kB, work %ld/%ld us: per round trip wall %.2f us, "
      "CPU %.2f us (kernel %.2f us)\n",
      g_config.threads ? "two threads" : "two processes", g_config.yield ? "sched_yield" : "futex",
      g_config.cpu, g_config.touch_bytes / 1024U, g_config.work_us[0], g_config.work_us[1],
      static_cast<double>(t1 - t0) * 1e-3 / n, cpu * 1e6 / n, sys * 1e6 / n);
  return 0;
}
