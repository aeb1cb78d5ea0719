// SPDX-License-Identifier: MIT
#include "process.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

extern char** environ;

namespace halemu::test {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

bool Exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

std::string MakeTempDir(const std::string& prefix) {
  std::string tmpl = "/tmp/" + prefix + "-XXXXXX";
  return mkdtemp(tmpl.data()) != nullptr ? tmpl : std::string();
}

ProcessResult RunProcess(const std::vector<std::string>& args, const std::string& dir,
                         const ProcessOptions& options) {
  ProcessResult r;
  if (args.empty()) {
    ADD_FAILURE() << "RunProcess: no program";
    return r;
  }
  // stdout and stderr into files
  const std::string out_path = dir + "/stdout.txt", err_path = dir + "/stderr.txt";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  // argv and the environment (without HALEMU_* unless kept, plus the extra entries)
  std::vector<std::string> argv_text = args;
  std::vector<char*> argv;
  argv.reserve(argv_text.size() + 1);
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e) {
    if (options.keep_halemu_env || std::string(*e).rfind("HALEMU_", 0) != 0) {
      env_text.emplace_back(*e);
    }
  }
  env_text.insert(env_text.end(), options.env.begin(), options.env.end());
  std::vector<char*> envp;
  envp.reserve(env_text.size() + 1);
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    ADD_FAILURE() << "cannot start " << args[0];
    return r;
  }
  // Ctrl-C on cue: after a time, or once stdout shows a text (or the child has ended)
  if (options.interrupt_after_ms > 0) {
    const timespec ts{options.interrupt_after_ms / 1000,
                      (options.interrupt_after_ms % 1000) * 1000000L};
    nanosleep(&ts, nullptr);
    kill(pid, SIGINT);
  } else if (!options.interrupt_when_stdout_has.empty()) {
    // (waitid with WNOWAIT: an ended child is seen, not reaped, so its status stays for below)
    auto running = [pid] {
      siginfo_t info{};
      return waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
             info.si_pid == 0;
    };
    while (ReadFile(out_path).find(options.interrupt_when_stdout_has) == std::string::npos &&
           running()) {
      const timespec slice{0, 2000000L};
      nanosleep(&slice, nullptr);
    }
    kill(pid, SIGINT);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadFile(out_path);
  r.err = ReadFile(err_path);
  return r;
}

}  // namespace halemu::test
