// SPDX-License-Identifier: MIT
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

/// The firmware as a child process of the emulator: started with posix_spawn in its own
/// process group (a Ctrl-C reaches the emulator, which then stops it in order), stdout and
/// stderr to a file, stopped with SIGTERM, then SIGKILL after a grace period.
namespace halemu::emu {

/// One child process.
class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();  ///< kills a child still running (SIGKILL) and reaps it
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Starts `path` with `args` (without argv[0]), stdin from /dev/null, stdout and stderr
  /// appended to `output_path`. Returns false with *error (path, reason) if it cannot.
  bool Start(const std::string& path, const std::vector<std::string>& args,
             const std::string& output_path, std::string* error);
  /// True while the child runs; reaps it (without waiting) once it has ended.
  bool Running();
  /// Stops the child: SIGTERM, waits up to grace_ms, then SIGKILL and waits. Returns true
  /// if it ended by itself within the grace period (after SIGTERM or before).
  bool Stop(int grace_ms);
  /// True once the child has ended and was reaped.
  bool Ended() const { return ended_; }
  /// Exit code of a child that exited (-1 otherwise).
  int ExitCode() const { return exit_code_; }
  /// Signal that ended the child (0 if it exited).
  int Signal() const { return signal_; }
  /// "exit code 1", "killed by signal 9 (Killed)", "running".
  std::string Describe() const;
  pid_t pid() const { return pid_; }
  /// Waits up to timeout_ms for the child to end and reaps it; true once it has ended. Woken
  /// at the end itself (a pidfd), not on a polling tick.
  bool WaitEnd(int timeout_ms);

 private:
  void Record(int status);

  pid_t pid_ = -1;
  bool ended_ = false;
  int exit_code_ = -1;
  int signal_ = 0;
};

/// Waits up to timeout_ms until one of the processes `pids` (children of this one) ends,
/// without reaping it; returns at once if one has already ended. (A pidfd each, one poll;
/// where pidfds are missing, sleeps the timeout.)
void WaitForAnyEnd(const std::vector<pid_t>& pids, int timeout_ms);

/// The last `max_lines` lines (at most max_bytes bytes) of a text file, "" if unreadable.
std::string FileTail(const std::string& path, int max_lines = 20, long max_bytes = 4096);

}  // namespace halemu::emu
