// SPDX-License-Identifier: MIT
#include "cpu_placement.hpp"

#include <sched.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace halemu::emu::run {

std::vector<int> AllowedCpus() {
  std::vector<int> cpus;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

namespace {

bool ParseCpu(const std::string& text, int* cpu) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  *cpu = std::atoi(text.c_str());
  return *cpu < CPU_SETSIZE;
}

bool Pin(pid_t pid, int cpu, std::string* error) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(pid, sizeof set, &set) != 0) {
    *error = "cannot pin " + std::string(pid == 0 ? "halemu" : "the firmware") + " to CPU " +
             std::to_string(cpu) + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace

bool ParseCpuPlacement(const std::string& text, CpuPlacement* out, std::string* error) {
  *out = CpuPlacement{};
  const size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : text.substr(colon + 1);
  const std::vector<int> allowed = AllowedCpus();
  auto bad = [&](const std::string& why) {
    std::string cpus;
    for (int c : allowed) cpus += (cpus.empty() ? "" : ",") + std::to_string(c);
    *error = "--cpu " + text + ": " + why +
             " (allowed: auto | none | same[:CPU] | split[:CPU,CPU]; this process may use CPUs " + cpus +
             ")";
    return false;
  };
  auto check = [&](int cpu) {
    for (int c : allowed) {
      if (c == cpu) return true;
    }
    return false;
  };
  if (kind == "none" && arg.empty()) return true;
  if (kind == "auto" && arg.empty()) {
    out->kind = CpuPlacement::Kind::kAuto;
    return true;
  }
  if (kind == "same") {
    out->kind = CpuPlacement::Kind::kSame;
    if (!arg.empty() && !ParseCpu(arg, &out->emulator_cpu)) return bad("not a CPU number");
    if (out->emulator_cpu >= 0 && !check(out->emulator_cpu)) return bad("CPU not allowed");
    return true;
  }
  if (kind == "split") {
    out->kind = CpuPlacement::Kind::kSplit;
    if (!arg.empty()) {
      const size_t comma = arg.find(',');
      if (comma == std::string::npos || !ParseCpu(arg.substr(0, comma), &out->emulator_cpu) ||
          !ParseCpu(arg.substr(comma + 1), &out->firmware_cpu)) {
        return bad("expected two CPU numbers");
      }
      if (!check(out->emulator_cpu) || !check(out->firmware_cpu)) return bad("CPU not allowed");
      if (out->emulator_cpu == out->firmware_cpu) return bad("split needs two different CPUs");
    } else if (allowed.size() < 2) {
      return bad("split needs two CPUs");
    }
    return true;
  }
  return bad("unknown placement");
}

bool ApplyCpuPlacement(const CpuPlacement& placement, pid_t firmware_pid, std::string* error,
                       CpuPlacement* applied) {
  if (applied != nullptr) *applied = placement;
  if (placement.kind == CpuPlacement::Kind::kNone || placement.kind == CpuPlacement::Kind::kAuto) {
    return true;
  }
  const std::vector<int> allowed = AllowedCpus();
  if (allowed.empty()) {
    *error = std::string("cannot read this process's CPUs: ") + std::strerror(errno);
    return false;
  }
  // default: the CPU halemu runs on now (two runs started together land on two CPUs, so a
  // campaign's jobs do not pile onto the first one)
  int now = sched_getcpu();
  bool now_allowed = false;
  for (int c : allowed) now_allowed = now_allowed || c == now;
  if (!now_allowed) now = allowed[0];
  const int mine = placement.emulator_cpu >= 0 ? placement.emulator_cpu : now;
  int theirs = mine;
  if (placement.kind == CpuPlacement::Kind::kSplit) {
    if (placement.firmware_cpu >= 0) {
      theirs = placement.firmware_cpu;
    } else {
      if (allowed.size() < 2) {
        *error = "--cpu split needs two CPUs; this process may use one";
        return false;
      }
      theirs = allowed[0] == mine ? allowed[1] : allowed[0];
    }
  }
  if (applied != nullptr) {
    applied->emulator_cpu = mine;
    applied->firmware_cpu = theirs;
  }
  return Pin(0, mine, error) && Pin(firmware_pid, theirs, error);
}

std::string Describe(const CpuPlacement& placement) {
  switch (placement.kind) {
    case CpuPlacement::Kind::kNone:
      return "none";
    case CpuPlacement::Kind::kAuto:
      return "auto";
    case CpuPlacement::Kind::kSame:
      return placement.emulator_cpu >= 0 ? "same:" + std::to_string(placement.emulator_cpu)
                                         : "same";
    case CpuPlacement::Kind::kSplit:
      return placement.emulator_cpu >= 0 ? "split:" + std::to_string(placement.emulator_cpu) +
                                               "," + std::to_string(placement.firmware_cpu)
                                         : "split";
  }
  return "none";
}

}  // namespace halemu::emu::run
