// SPDX-License-Identifier: MIT
#pragma once

#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

/// Where the wall time of a `halemu run` goes, measured in the run itself (summary.json
/// "performance", docs/performance.md): the physics alone (Plant::Advance) against the whole
/// loop of the same scenario in the same run, so the ratio does not depend on how loaded the
/// machine is between two runs. Two vDSO clock reads per timed block (~50 ns).
namespace halemu::emu {

/// Monotonic clock, ns.
inline uint64_t ProfileNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

/// Wall time per component of the lockstep loop, ns.
struct LoopProfile {
  uint64_t physics_ns = 0;  ///< Plant::Advance: physics engine, device models, patient
  uint64_t answer_ns = 0;   ///< SYNC sent to both commands heard: the firmware's work + IPC
  uint64_t bus_ns = 0;      ///< node adapters, timing model, sending, draining
  uint64_t record_ns = 0;   ///< trace.csv row, oracle, can.log lines
  uint64_t period_max_ns = 0;  ///< longest wall time of one period (a stall shows here)
  uint64_t physics_cpu_sampled_ns = 0;  ///< thread CPU time of the sampled Plant::Advance calls
  uint64_t physics_cpu_samples = 0;     ///< how many were sampled
};

/// A lap timer over one period's blocks: each Lap charges the time since the previous lap
/// (or the start) to a sum, so consecutive blocks share one clock read (a period is timed
/// with one read per block instead of two).
class LapClock {
 public:
  explicit LapClock(uint64_t start_ns) : start_ns_(start_ns), last_ns_(start_ns) {}
  /// Adds the time since the last lap to *sum_ns; the time now, ns.
  uint64_t Lap(uint64_t* sum_ns) {
    const uint64_t now = ProfileNowNs();
    *sum_ns += now - last_ns_;
    last_ns_ = now;
    return now;
  }
  /// The last lap's time minus the start, ns.
  uint64_t Elapsed() const { return last_ns_ - start_ns_; }

 private:
  uint64_t start_ns_;
  uint64_t last_ns_;
};

/// This thread's CPU time, ns (a syscall on most kernels: use sparingly).
inline uint64_t ThreadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

/// Adds the wall time of its scope to *sum_ns.
class ScopedProfile {
 public:
  explicit ScopedProfile(uint64_t* sum_ns) : sum_ns_(sum_ns), start_ns_(ProfileNowNs()) {}
  ~ScopedProfile() { *sum_ns_ += ProfileNowNs() - start_ns_; }
  ScopedProfile(const ScopedProfile&) = delete;
  ScopedProfile& operator=(const ScopedProfile&) = delete;

 private:
  uint64_t* sum_ns_;
  uint64_t start_ns_;
};

/// CPU time and peak resident memory of a process.
struct ProcessResources {
  bool known = false;     ///< the figures could be read
  double cpu_s = 0.0;     ///< user + system CPU time, s
  uint64_t peak_rss_kB = 0;  ///< high-water mark of the resident set, kB
};

/// This process (getrusage).
inline ProcessResources SelfResources() {
  ProcessResources r;
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return r;
  r.known = true;
  r.cpu_s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
            static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
  r.peak_rss_kB = static_cast<uint64_t>(u.ru_maxrss);
  return r;
}

/// A running child `pid` (/proc/PID/stat utime + stime, /proc/PID/status VmHWM); read it
/// before the child ends.
inline ProcessResources ChildResources(long pid) {
  ProcessResources r;
  if (pid <= 0) return r;
  const std::string base = "/proc/" + std::to_string(pid);
  // stat: the fields after the ")" of the command name; utime and stime are fields 14, 15
  if (std::FILE* f = std::fopen((base + "/stat").c_str(), "r")) {
    char buf[1024];
    const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    std::fclose(f);
    buf[n] = '\0';
    const char* p = std::strrchr(buf, ')');
    unsigned long long utime = 0, stime = 0;
    if (p != nullptr &&
        std::sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &utime,
                    &stime) == 2) {
      r.known = true;
      r.cpu_s = static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
    }
  }
  if (std::FILE* f = std::fopen((base + "/status").c_str(), "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f) != nullptr) {
      unsigned long long kb = 0;
      if (std::sscanf(line, "VmHWM: %llu kB", &kb) == 1) r.peak_rss_kB = kb;
    }
    std::fclose(f);
  }
  return r;
}

}  // namespace halemu::emu
