// SPDX-License-Identifier: MIT
// A batch of isolated `halemu run` children: shards (explicit or a Slurm array task's),
// exact replay commands, completeness, --keep, the parallel executor with resume, the
// manifest (batch.hpp, docs/cluster.md).
#include "halemu/emu/app/batch.hpp"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "halemu/emu/app/child_process.hpp"
#include "halemu/emu/json.hpp"
#include "halemu/emu/log.hpp"
#include "halemu/emu/report/report.hpp"

namespace halemu::emu::batch {

namespace {

namespace fs = std::filesystem;

uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

std::atomic<int> g_batch_signal{0};
extern "C" void OnBatchSignal(int signo) { g_batch_signal.store(signo); }

// a whole number in [lo, hi] from all of `text`
bool WholeNumber(const std::string& text, long lo, long hi, long* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end == nullptr || *end != '\0' || v < lo || v > hi) return false;
  *value = v;
  return true;
}

}  // namespace

Environment SystemEnvironment() {
  return [](const char* name) -> const char* { return std::getenv(name); };
}

bool ParseShardText(const std::string& text, Shard* shard, std::string* error) {
  const size_t slash = text.find('/');
  long i = 0, n = 0;
  if (slash == std::string::npos || !WholeNumber(text.substr(0, slash), -1000000, 1000000, &i) ||
      !WholeNumber(text.substr(slash + 1), -1000000, 1000000, &n)) {
    *error = "--shard " + text + ": expected i/n, e.g. 2/4 (or a bare --shard in a Slurm array task)";
    return false;
  }
  if (n < 1 || n > 10000 || i < 1 || i > n) {
    *error = "--shard " + text + ": need 1 <= i <= n <= 10000";
    return false;
  }
  shard->index = static_cast<int>(i);
  shard->count = static_cast<int>(n);
  shard->from_slurm = false;
  return true;
}

bool ShardFromSlurm(const Environment& env, Shard* shard, std::string* error) {
  // the array task's variables, each a whole number
  auto read = [&](const char* name, bool required, long fallback, long* v) {
    const char* text = env(name);
    if (text == nullptr || *text == '\0') {
      if (!required) {
        *v = fallback;
        return true;
      }
      *error = std::string("--shard without i/n: ") + name +
               " is not set (not a Slurm array task; give --shard i/n)";
      return false;
    }
    if (!WholeNumber(text, 0, 100000000, v)) {
      *error = std::string("--shard without i/n: ") + name + "='" + text +
               "' is not a whole number >= 0";
      return false;
    }
    return true;
  };
  long id = 0, count = 0, min = 0, step = 1;
  if (!read("SLURM_ARRAY_TASK_ID", true, 0, &id) ||
      !read("SLURM_ARRAY_TASK_COUNT", true, 0, &count) ||
      !read("SLURM_ARRAY_TASK_MIN", true, 0, &min) ||
      !read("SLURM_ARRAY_TASK_STEP", false, 1, &step)) {
    return false;
  }
  if (step < 1) step = 1;
  // indices need not start at 0 nor be contiguous: the position in the array
  const long position = (id - min) / step;
  if (count < 1 || count > 10000 || id < min || (id - min) % step != 0 || position >= count) {
    *error = "--shard without i/n: array task " + std::to_string(id) + " (min " +
             std::to_string(min) + ", step " + std::to_string(step) + ", count " +
             std::to_string(count) + ") is not a position 1.." + std::to_string(count) +
             " of the array (need 1 <= count <= 10000)";
    return false;
  }
  shard->index = static_cast<int>(position + 1);
  shard->count = static_cast<int>(count);
  shard->from_slurm = true;
  return true;
}

bool ResolveShard(const std::string& text, bool has_value, const Environment& env, Shard* shard,
                  std::string* error) {
  return has_value ? ParseShardText(text, shard, error) : ShardFromSlurm(env, shard, error);
}

std::vector<BatchRun> SelectShardRuns(const std::vector<BatchRun>& all, const Shard& shard) {
  std::vector<BatchRun> out;
  for (const BatchRun& r : all) {
    if (r.index % shard.count == shard.index - 1) out.push_back(r);
  }
  return out;
}

std::string ExpandShardPattern(const std::string& pattern, const Shard& shard) {
  const std::string width = std::to_string(std::to_string(shard.count).size());
  char number[32];
  std::snprintf(number, sizeof number, ("%0" + width + "d").c_str(), shard.index);
  std::string out = pattern;
  for (size_t at = out.find("{shard}"); at != std::string::npos; at = out.find("{shard}", at)) {
    out.replace(at, 7, number);
    at += std::string(number).size();
  }
  return out;
}

std::string RunDir(const std::string& out_dir, const BatchRun& run) {
  return out_dir + "/runs/" + run.id;
}

std::string ShellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-+=/.,:@%") == std::string::npos) {
    return s;
  }
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string ReplayCommand(const std::string& self_path, const BatchRun& run,
                          const std::string& run_dir) {
  std::string c = ShellQuote(self_path.empty() ? "halemu" : self_path);
  for (const std::string& a : run.args) c += " " + ShellQuote(a);
  return c + " --out " + ShellQuote(run_dir);
}

bool RunComplete(const std::string& run_dir) {
  json::Json s;
  if (!json::TryReadFile(run_dir + "/summary.json", &s, nullptr) || !s.is_object()) return false;
  const auto interrupted = s.find("interrupted");
  return !(interrupted != s.end() && interrupted->is_boolean() && interrupted->get<bool>());
}

bool ParseKeep(const std::string& text, Keep* keep, std::string* error) {
  if (text == "all") {
    *keep = Keep::kAll;
  } else if (text == "failing") {
    *keep = Keep::kFailing;
  } else if (text == "none") {
    *keep = Keep::kNone;
  } else {
    *error = "--keep " + text + ": expected failing, all or none";
    return false;
  }
  return true;
}

const char* KeepName(Keep keep) {
  switch (keep) {
    case Keep::kAll:
      return "all";
    case Keep::kFailing:
      return "failing";
    case Keep::kNone:
      return "none";
  }
  return "all";
}

void ApplyKeep(const std::string& run_dir, bool pass, Keep keep) {
  if (keep == Keep::kAll || (keep == Keep::kFailing && !pass)) return;
  // the bulky outputs go; summary.json (and the small firmware.yaml it names) stay
  std::error_code ec;
  for (const char* name : {"trace.csv", "can.log", "report.html", "firmware.stderr"}) {
    fs::remove(run_dir + "/" + name, ec);
  }
  fs::remove(run_dir + ".log", ec);
}

bool ExecuteRuns(const std::vector<BatchRun>& runs, const ExecuteOptions& opt,
                 const std::function<void(const RunOutcome&)>& on_done) {
  g_batch_signal.store(0);
  std::error_code mkdir_error;
  fs::create_directories(opt.out_dir + "/runs", mkdir_error);
  // Ctrl-C / SIGTERM (scancel, preemption): stop the running children, keep what finished
  struct sigaction sa {}, old_int {}, old_term {};
  sa.sa_handler = OnBatchSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  auto outcome_of = [&](const BatchRun& r) {
    RunOutcome o;
    o.run = &r;
    o.dir = RunDir(opt.out_dir, r);
    o.log = o.dir + ".log";
    o.command = ReplayCommand(opt.self_path, r, o.dir);
    return o;
  };
  size_t done = 0;
  int failed = 0;
  auto finish = [&](const RunOutcome& o) {
    ++done;
    if (opt.failed && opt.failed(o)) ++failed;
    on_done(o);
  };
  // resume: the complete runs are reported as they are, not run again
  std::vector<const BatchRun*> todo;
  for (const BatchRun& r : runs) {
    if (opt.resume && RunComplete(RunDir(opt.out_dir, r))) {
      RunOutcome o = outcome_of(r);
      o.resumed = true;
      json::Json s;
      if (json::TryReadFile(o.dir + "/summary.json", &s, nullptr) && s.is_object()) {
        o.exit_code = s.value("pass", false) == true ? 0 : 1;
        o.wall_s = s.contains("wall_time_s") && s["wall_time_s"].is_number()
                       ? s["wall_time_s"].get<double>()
                       : 0.0;
      } else {
        o.exit_code = 1;
      }
      finish(o);
    } else {
      todo.push_back(&r);
    }
  }

  struct Running {
    RunOutcome outcome;
    std::unique_ptr<ChildProcess> child;
    uint64_t start_ns = 0;
  };
  std::vector<Running> running;
  size_t next = 0;
  const uint64_t t0 = NowNs();
  uint64_t last_progress = 0;
  const size_t resumed = done;
  while (next < todo.size() || !running.empty()) {
    // start runs while cores are free
    while (g_batch_signal.load() == 0 && next < todo.size() &&
           running.size() < static_cast<size_t>(std::max(1, opt.jobs))) {
      const BatchRun& r = *todo[next++];
      Running job;
      job.outcome = outcome_of(r);
      // a rerun starts from an empty folder: nothing of an unfinished attempt is mixed in
      std::error_code ec;
      fs::remove_all(job.outcome.dir, ec);
      std::remove(job.outcome.log.c_str());
      std::vector<std::string> args = r.args;
      args.push_back("--out");
      args.push_back(job.outcome.dir);
      job.child = std::make_unique<ChildProcess>();
      job.start_ns = NowNs();
      std::string error;
      if (log::Enabled(log::Level::kDebug)) {
        std::string line = opt.label + ": starting " + opt.self_path;
        for (const std::string& a : args) line += " " + a;
        log::Debug(line + " (log " + job.outcome.log + ")");
      }
      if (!job.child->Start(opt.self_path, args, job.outcome.log, &error)) {
        job.outcome.start_error = "cannot start halemu: " + error;
        finish(job.outcome);
        continue;
      }
      running.push_back(std::move(job));
    }
    if (g_batch_signal.load() != 0) {
      for (auto& j : running) j.child->Stop(5000);
    }
    // collect the runs that ended
    for (auto it = running.begin(); it != running.end();) {
      if (it->child->Running()) {
        ++it;
        continue;
      }
      RunOutcome o = it->outcome;
      o.exit_code = it->child->Signal() == 0 ? it->child->ExitCode() : -1;
      o.wall_s = static_cast<double>(NowNs() - it->start_ns) * 1e-9;
      it = running.erase(it);
      // a run stopped by our signal did not finish: not reported
      if (g_batch_signal.load() != 0 && !RunComplete(o.dir)) continue;
      finish(o);
    }
    if (g_batch_signal.load() != 0 && running.empty()) break;
    // progress: done / failed / ETA
    const uint64_t now = NowNs();
    if (opt.progress &&
        (now - last_progress > 2000000000ULL || (next >= todo.size() && running.empty()))) {
      last_progress = now;
      const double elapsed = static_cast<double>(now - t0) * 1e-9;
      const size_t ran = done - resumed;
      const double eta = ran > 0 ? elapsed / static_cast<double>(ran) *
                                       static_cast<double>(runs.size() - done)
                                 : std::nan("");
      char line[256];
      std::snprintf(line, sizeof line, "%s: %zu/%zu done (%zu resumed), %d failed, %.0f s elapsed, ETA %s",
                   opt.label.c_str(), done, runs.size(), resumed, failed, elapsed,
                   std::isfinite(eta) ? (std::to_string(static_cast<int>(eta + 0.5)) + " s").c_str()
                                      : "?");
      log::Progress(line);
    }
    if (!running.empty()) {
      // until a run ends (its pidfd), at most 20 ms (a signal, the progress line)
      std::vector<pid_t> pids;
      for (const auto& j : running) pids.push_back(j.child->pid());
      WaitForAnyEnd(pids, 20);
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return g_batch_signal.load() == 0;
}

void WriteManifest(const std::string& out_dir, const std::string& kind, const std::string& name,
                   const std::string& file, const Shard& shard, size_t matrix_runs,
                   const std::vector<BatchRun>& runs, const std::string& self_path) {
  json::Json m = json::Json::object();
  m["schema"] = "halemu-batch/1";
  m["kind"] = kind;
  m["name"] = name;
  m["file"] = file;
  m["shard"] = shard.Text();
  m["matrix_runs"] = matrix_runs;
  m["pid"] = getpid();
  json::Json ids = json::Json::array();
  json::Json commands = json::Json::object();
  for (const BatchRun& r : runs) {
    ids.push_back(r.id);
    commands[r.id] = ReplayCommand(self_path, r, RunDir(out_dir, r));
  }
  m["runs"] = std::move(ids);
  m["commands"] = std::move(commands);
  json::WriteFile(out_dir + "/batch.json", m, 2, 0);
}

bool DriveBatch(const std::vector<BatchRun>& runs, const BatchDrive& drive,
                const std::function<bool(const RunOutcome&)>& passes,
                const std::function<bool(const RunOutcome&)>& record) {
  const std::string& out = drive.execute.out_dir;
  WriteManifest(out, drive.kind, drive.name, drive.file, drive.shard, drive.matrix_runs, runs,
                drive.execute.self_path);
  // the run report's script, once for every run of the folder (their pages load it)
  if (drive.keep != Keep::kNone) {
    const std::string path = out + "/assets/report.js";
    std::error_code ec;
    fs::create_directories(out + "/assets", ec);
    const std::string script = report::ReportScript();
    if (!fs::exists(path, ec) || fs::file_size(path, ec) != script.size()) {
      std::ofstream(path + ".part", std::ios::binary) << script;
      std::rename((path + ".part").c_str(), path.c_str());
    }
    setenv(report::kSharedScriptEnv, path.c_str(), 1);
  }
  ExecuteOptions eo = drive.execute;
  eo.failed = [&passes](const RunOutcome& o) { return !passes(o); };
  const bool finished = ExecuteRuns(runs, eo, [&](const RunOutcome& o) {
    const bool pass = record(o);
    ApplyKeep(o.dir, pass, drive.keep);
  });
  unsetenv(report::kSharedScriptEnv);
  return finished;
}

}  // namespace halemu::emu::batch
