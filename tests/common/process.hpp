// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

/// Helpers of the tests that run the real executables (halemu, hal-firmware, tools) as child
/// processes: no shell, output to files, a clean environment, SIGINT on cue.
namespace halemu::test {

/// The whole content of a file ("" when it cannot be read).
std::string ReadFile(const std::string& path);

/// Writes `text` to `path`, replacing it.
void WriteFile(const std::string& path, const std::string& text);

/// True if something exists at `path`.
bool Exists(const std::string& path);

/// A new empty folder /tmp/<prefix>-XXXXXX (short: sockets may live in it); "" on failure.
std::string MakeTempDir(const std::string& prefix);

/// What a finished child process did.
struct ProcessResult {
  int exit_code = -1;  ///< its exit status; 128 + the signal if a signal ended it; -1: not started
  std::string out;     ///< its stdout
  std::string err;     ///< its stderr
};

/// How RunProcess runs it.
struct ProcessOptions {
  std::vector<std::string> env;  ///< NAME=VALUE entries added to the environment
  /// the caller's HALEMU_* variables are left out unless this is set (a developer's
  /// HALEMU_FIRMWARE must not change what a test runs)
  bool keep_halemu_env = false;
  int interrupt_after_ms = 0;  ///< > 0: SIGINT this long after the start
  /// not empty: SIGINT as soon as the child's stdout contains this text (checked every 2 ms)
  std::string interrupt_when_stdout_has;
};

/// Runs args[0] (a path, not searched in PATH) with args as its argv, stdout and stderr into
/// `dir`/stdout.txt and `dir`/stderr.txt, and waits for it to end. A program that cannot be
/// started is a test failure (ADD_FAILURE) and exit_code -1.
ProcessResult RunProcess(const std::vector<std::string>& args, const std::string& dir,
                         const ProcessOptions& options = {});

}  // namespace halemu::test
