// SPDX-License-Identifier: MIT
#include "placement_choice.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "halemu/emu/json_text.hpp"

namespace halemu::emu::run {

namespace {

// "cpu3 1 2 3 ..." -> its counters; false for any other line
bool ParseCpuLine(const std::string& line, CpuTicks* out) {
  if (line.size() < 4 || line.compare(0, 3, "cpu") != 0 || line[3] < '0' || line[3] > '9') {
    return false;
  }
  std::istringstream in(line.substr(3));
  int cpu = -1;
  if (!(in >> cpu) || cpu < 0) return false;
  uint64_t field[10] = {};
  int n = 0;
  while (n < 10 && in >> field[n]) ++n;
  // user nice system idle [iowait irq softirq steal guest guest_nice]; guest and guest_nice
  // are already inside user and nice
  if (n < 4) return false;
  out->cpu = cpu;
  out->idle = field[3] + (n > 4 ? field[4] : 0);
  out->total = 0;
  for (int i = 0; i < std::min(n, 8); ++i) out->total += field[i];
  return true;
}

const CpuTicks* Find(const CpuSample& s, int cpu) {
  for (const auto& c : s.cpus) {
    if (c.cpu == cpu) return &c;
  }
  return nullptr;
}

}  // namespace

CpuSample ParseProcStat(const std::string& text) {
  CpuSample s;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    CpuTicks t;
    if (ParseCpuLine(line, &t)) {
      s.cpus.push_back(t);
    } else if (line.compare(0, 14, "procs_running ") == 0) {
      s.procs_running = std::atoi(line.c_str() + 14);
    }
  }
  s.ok = !s.cpus.empty();
  return s;
}

CpuSample ReadCpuSample() {
  std::ifstream f("/proc/stat");
  if (!f) return {};
  std::stringstream text;
  text << f.rdbuf();
  return ParseProcStat(text.str());
}

PlacementChoice ChoosePlacement(const PlacementInputs& in, int split_spin_us) {
  PlacementChoice c;
  c.placement.kind = CpuPlacement::Kind::kSame;
  auto same_on = [&](int cpu, const std::string& why) {
    c.placement.kind = CpuPlacement::Kind::kSame;
    c.placement.emulator_cpu = cpu;
    c.placement.firmware_cpu = cpu;
    c.spin_us = 0;
    c.reason = "auto: same (" + why + ")";
    return c;
  };
  int fallback = in.current_cpu;
  if (std::find(in.allowed.begin(), in.allowed.end(), fallback) == in.allowed.end()) {
    fallback = in.allowed.empty() ? 0 : in.allowed.front();
  }
  if (in.allowed.size() < 2) return same_on(fallback, "this process may use one CPU");
  if (!in.before.ok || !in.after.ok || in.ticks_per_s <= 0) {
    return same_on(fallback, "/proc/stat not readable");
  }
  // each allowed CPU's idle share over the window; halemu's own setup ran on the CPU it is on
  // now (the scheduler keeps a busy thread where it is), so that CPU's share adds it back
  struct Share {
    int cpu;
    double free;  // idle share, plus this process's own on the CPU it ran on
  };
  std::vector<Share> shares;
  double window_ticks = 0.0;
  for (int cpu : in.allowed) {
    const CpuTicks* a = Find(in.before, cpu);
    const CpuTicks* b = Find(in.after, cpu);
    if (a == nullptr || b == nullptr || b->total < a->total || b->idle < a->idle) continue;
    const double total = static_cast<double>(b->total - a->total);
    const double idle = static_cast<double>(b->idle - a->idle);
    shares.push_back({cpu, total > 0.0 ? std::min(1.0, idle / total) : 0.0});
    window_ticks = std::max(window_ticks, total);
  }
  c.window_s = window_ticks / static_cast<double>(in.ticks_per_s);
  if (shares.size() < 2 || c.window_s < kMinWindowS) {
    c.window_s = 0.0;
    return same_on(fallback, "no measurement: window shorter than " + json::Num(kMinWindowS) +
                                 " s");
  }
  const double self_share = std::clamp(in.self_cpu_s / c.window_s, 0.0, 1.0);
  for (auto& s : shares) {
    if (s.cpu == in.current_cpu) s.free = std::min(1.0, s.free + self_share);
  }
  // most idle first; ties: the current CPU first, then the lower number
  std::stable_sort(shares.begin(), shares.end(), [&](const Share& x, const Share& y) {
    if (x.free != y.free) return x.free > y.free;
    return (x.cpu == in.current_cpu) > (y.cpu == in.current_cpu);
  });
  const Share& mine = shares[0];
  const Share& theirs = shares[1];
  c.second_cpu_free = theirs.free;
  char figures[200];
  std::snprintf(figures, sizeof figures,
                "free share over the %.3f s setup: CPU %d %.2f, CPU %d %.2f (idle, and this "
                "process's own %.2f on CPU %d); %d tasks runnable at its end",
                c.window_s, mine.cpu, mine.free, theirs.cpu, theirs.free, self_share,
                in.current_cpu, in.after.procs_running);
  // runnable now besides this thread: the firmware needs one CPU of the machine more
  const int machine_cpus = static_cast<int>(in.after.cpus.size());
  const bool runnable_leaves_one =
      in.after.procs_running < 0 || in.after.procs_running + 1 <= machine_cpus;
  if (mine.free < kSplitMinIdleShare || theirs.free < kSplitMinIdleShare) {
    return same_on(mine.cpu, std::string("no second free core: ") + figures);
  }
  if (!runnable_leaves_one) {
    return same_on(mine.cpu, std::string("other tasks runnable now: ") + figures);
  }
  c.placement.kind = CpuPlacement::Kind::kSplit;
  c.placement.emulator_cpu = mine.cpu;
  c.placement.firmware_cpu = theirs.cpu;
  c.spin_us = split_spin_us;
  c.reason = std::string("auto: split, receivers spin ") + std::to_string(split_spin_us) +
             " us (a second core free: " + figures + ")";
  return c;
}

}  // namespace halemu::emu::run
