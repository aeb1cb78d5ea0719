// SPDX-License-Identifier: MIT
// halemu-bus-budget [PROFILE...]: prints the worst-case bus budget of the protocol for each
// profile (default: the default profile) as Markdown; exit 1 if any exceeds 70 %.
// halemu-bus-budget --version: the version.
#include <cstdio>
#include <cstring>
#include <string>

#include "halemu/bridge/bus_budget.hpp"

int main(int argc, char** argv) {
  using namespace halemu::bridge;
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("%s\n", HALEMU_VERSION);
    return 0;
  }
  int status = 0;
  for (int i = 1; i < argc || i == 1; ++i) {
    BusProfile profile = DefaultBusProfile();
    std::string error;
    if (i < argc && !ParseBusProfile(argv[i], &profile, &error)) {
      std::fprintf(stderr, "halemu-bus-budget: %s\n", error.c_str());
      return 2;
    }
    const BusBudget budget = ComputeBudget(profile);
    std::fputs(FormatBudgetMarkdown(budget).c_str(), stdout);
    if (budget.total_load > kMaxBusLoad) {
      std::fprintf(stderr, "halemu-bus-budget: %s: worst-case load %.1f %% exceeds %.0f %%\n",
                   Describe(profile).c_str(), 100.0 * budget.total_load, 100.0 * kMaxBusLoad);
      status = 1;
    }
    if (i + 1 < argc) std::fputs("\n", stdout);
    if (argc == 1) break;
  }
  return status;
}
