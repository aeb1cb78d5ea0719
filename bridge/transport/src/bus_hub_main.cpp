// SPDX-License-Identifier: MIT
// halemu-bus-hub PATH [--log FILE]: a userspace CAN bus hub in the foreground until SIGINT /
// SIGTERM. Members connect with the interface string userspace:PATH. halemu-bus-hub --version:
// the version.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "halemu/bridge/userspace_bus.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("%s\n", HALEMU_VERSION);
    return 0;
  }
  if (argc != 2 && !(argc == 4 && std::strcmp(argv[2], "--log") == 0)) {
    std::fprintf(stderr, "usage: halemu-bus-hub PATH [--log FILE]\n");
    return 2;
  }
  halemu::bridge::HubOptions options;
  if (argc == 4) options.log_path = argv[3];
  halemu::bridge::UserspaceBusHub hub(argv[1], options);
  std::string error;
  if (!hub.Start(&error)) {
    std::fprintf(stderr, "halemu-bus-hub: %s\n", error.c_str());
    return 1;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::fprintf(stderr, "halemu-bus-hub: listening on %s\n", argv[1]);
  while (g_stop == 0) pause();
  const auto stats = hub.Stats();
  hub.Stop();
  std::fprintf(stderr, "halemu-bus-hub: %llu frames relayed, %llu deliveries dropped\n",
               static_cast<unsigned long long>(stats.frames),
               static_cast<unsigned long long>(stats.dropped));
  return 0;
}
