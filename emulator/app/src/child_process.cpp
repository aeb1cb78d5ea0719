// SPDX-License-Identifier: MIT
#include "halemu/emu/app/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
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

bool ChildProcess::Stop(int grace_ms) {
  if (pid_ <= 0) return true;
  if (!Running()) return true;
  kill(pid_, SIGTERM);
  // poll for the end within the grace period
  for (int waited_ms = 0; waited_ms < grace_ms; waited_ms += 10) {
    if (!Running()) return true;
    timespec ts{0, 10 * 1000 * 1000};
    nanosleep(&ts, nullptr);
  }
  if (!Running()) return true;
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
