// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>

/// The file, clock and signal utilities of `halemu run` (run.cpp and its units): nothing here
/// knows about the bus, the firmware or the world.
namespace halemu::emu::run {

/// Bad input or a broken setup, carrying the message for exit 2 (thrown during setup only).
struct SetupError {
  std::string message;
};

/// Monotonic clock, ns.
uint64_t MonotonicNs();
/// Sleeps until monotonic time t_ns; returns early once a signal was caught (SignalCaught()).
void SleepUntilNs(uint64_t t_ns);

/// Installs the SIGINT / SIGTERM handlers that end a run in order (no SA_RESTART: a blocking
/// wait returns at once) and ignores SIGPIPE.
void InstallSignalHandlers();
/// The signal caught since InstallSignalHandlers (SIGINT, SIGTERM), 0 if none.
int SignalCaught();
/// Test hook: raises SIGINT if $HALEMU_TEST_SIGINT_AT equals `moment` (run_halemu_test.cpp).
void SigintForTest(const char* moment);

/// A regular file we may execute.
bool IsExecutableFile(const std::string& path);
/// An existing directory.
bool IsDirectory(const std::string& path);
/// The folder part of a path ("." without a slash, "/" for "/x").
std::string Dirname(const std::string& path);
/// `path` made absolute against the working directory (unchanged if already absolute).
std::string Absolute(const std::string& path);
/// mkdir -p; false with *error (the part that failed and why).
bool MakeDirs(const std::string& path, std::string* error);
/// `s` quoted for a POSIX shell (unchanged if it needs no quotes).
std::string ShellQuote(const std::string& s);
/// Removes the outputs of an earlier run in `dir` (an earlier run's must not pass for this
/// one's): summary.json, trace.csv, can.log, firmware.*, report.html and their .part files.
void RemoveOutputs(const std::string& dir);

}  // namespace halemu::emu::run
