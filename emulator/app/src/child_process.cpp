// SPDX-License-Identifier: MIT
#include "halemu/emu/app/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

extern char** environ;

namespace halemu::emu {

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !ended_) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

bool ChildProcess::Start(const std::string& path, const std::vector<std::string>& args,
                         const std::string& output_path, std::string* error) {
  // file actions: stdin /dev/null, stdout and stderr to the log
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, output_path.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // its own process group, default signal dispositions and mask
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<std::string> argv_text;
  argv_text.push_back(path);
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawn(&pid_, path.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    pid_ = -1;
    *error = "cannot start '" + path + "': " + std::strerror(rc);
    return false;
  }
  ended_ = false;
  exit_code_ = -1;
  signal_ = 0;
  return true;
}

void ChildProcess::Record(int status) {
  ended_ = true;
  if (WIFEXITED(status)) {
    exit_code_ = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    signal_ = WTERMSIG(status);
  }
}

bool ChildProcess::Running() {
  if (pid_ <= 0 || ended_) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    Record(status);
    return false;
  }
  return true;
}

namespace {

int PidFd(pid_t pid) { return static_cast<int>(syscall(SYS_pidfd_open, pid, 0)); }

uint64_t NowMs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000U + static_cast<uint64_t>(ts.tv_nsec) / 1000000U;
}

}  // namespace

bool ChildProcess::WaitEnd(int timeout_ms) {
  if (!Running()) return true;
  const uint64_t end_ms = NowMs() + static_cast<uint64_t>(std::max(0, timeout_ms));
  const int fd = PidFd(pid_);
  for (;;) {
    const uint64_t now = NowMs();
    const int left_ms = now >= end_ms ? 0 : static_cast<int>(end_ms - now);
    if (fd >= 0) {
      // readable once the process has ended
      pollfd p{fd, POLLIN, 0};
      poll(&p, 1, left_ms);
    } else {
      // no pidfd: poll on a 1 ms tick
      timespec ts{0, 1000 * 1000};
      if (left_ms > 0) nanosleep(&ts, nullptr);
    }
    if (!Running() || left_ms == 0) break;
  }
  if (fd >= 0) close(fd);
  return !Running();
}

void WaitForAnyEnd(const std::vector<pid_t>& pids, int timeout_ms) {
  std::vector<pollfd> fds;
  for (pid_t pid : pids) {
    const int fd = PidFd(pid);
    if (fd < 0) {
      for (auto& f : fds) close(f.fd);
      usleep(static_cast<useconds_t>(timeout_ms) * 1000U);
      return;
    }
    fds.push_back(pollfd{fd, POLLIN, 0});
  }
  if (!fds.empty()) poll(fds.data(), fds.size(), timeout_ms);
  for (auto& f : fds) close(f.fd);
}

bool ChildProcess::Stop(int grace_ms) {
  if (pid_ <= 0) return true;
  if (!Running()) return true;
  kill(pid_, SIGTERM);
  // its end within the grace period (woken at the end: a run's stop costs no polling tick)
  if (WaitEnd(grace_ms)) return true;
  kill(pid_, SIGKILL);
  int status = 0;
  if (waitpid(pid_, &status, 0) == pid_) Record(status);
  return false;
}

std::string ChildProcess::Describe() const {
  if (pid_ <= 0) return "not started";
  if (!ended_) return "running";
  if (signal_ != 0) {
    return "killed by signal " + std::to_string(signal_) + " (" + strsignal(signal_) + ")";
  }
  return "exit code " + std::to_string(exit_code_);
}

std::string FileTail(const std::string& path, int max_lines, long max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const long size = static_cast<long>(in.tellg());
  const long start = size > max_bytes ? size - max_bytes : 0;
  in.seekg(start);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // keep the last max_lines lines
  int lines = 0;
  size_t pos = text.size();
  if (pos > 0 && text[pos - 1] == '\n') --pos;
  while (pos > 0) {
    if (text[pos - 1] == '\n' && ++lines >= max_lines) break;
    --pos;
  }
  return text.substr(pos);
}

}  // namespace halemu::emu
