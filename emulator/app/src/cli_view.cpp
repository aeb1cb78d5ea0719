// SPDX-License-Identifier: MIT
// `halemu view DIR`: replays a finished run in the patient monitor's page with a time slider
// (docs/report.md), served on loopback, or written to a self-contained HTML file.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "cli.hpp"
#include "output_mode.hpp"
#include "halemu/emu/app/run.hpp"
#include "halemu/emu/json.hpp"
#include "halemu/emu/report/live_monitor.hpp"
#include "halemu/emu/report/report.hpp"
#include "halemu/emu/log.hpp"

namespace halemu::emu::cli {

namespace {

// a string member of `r`, "" when absent or not a string
std::string Text(const json::Json& r, const char* key) {
  const auto it = r.is_object() ? r.find(key) : r.end();
  return it != r.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// `file` as a JSON object. Throws ReportError naming it.
json::Json ReadObject(const std::string& file) {
  json::Json root;
  std::string error;
  if (!json::TryReadFile(file, &root, &error) || !root.is_object()) {
    throw report::ReportError(error.empty() ? file + ": not a JSON object" : error);
  }
  return root;
}

// `path` under `dir` unless absolute (a table's folders are relative to it; older tables'
// absolute)
std::string Under(const std::string& dir, const std::string& path) {
  return !path.empty() && path.front() == '/' ? path : dir + "/" + path;
}

bool IsFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

// A comparison's folder: the first engine's nominal run. A three engines' comparison.json
// lists its pairs, each a two engines' comparison.json (pairs/<A>-vs-<B>/) whose runs'
// folders are relative to it: its first pair's.
std::string NominalRun(const std::string& dir) {
  const std::string file = dir + "/comparison.json";
  const json::Json root = ReadObject(file);
  const auto pairs = root.find("pairs");
  if (pairs != root.end() && pairs->is_array()) {
    if (pairs->empty() || Text((*pairs)[0], "comparison").empty()) {
      throw report::ReportError(file + ": 'pairs' names no pair's comparison.json");
    }
    const std::filesystem::path pair =
        std::filesystem::path(Under(dir, Text((*pairs)[0], "comparison")));
    return NominalRun(pair.parent_path().string());
  }
  for (const json::Json& r : root.value("runs", json::Json::array())) {
    if (Text(r, "kind") == "nominal" && !Text(r, "dir").empty()) return Under(dir, Text(r, "dir"));
  }
  throw report::ReportError(file + ": no nominal run in 'runs'");
}

// A campaign's or a population's folder: the first failing run of its table (`rows` of
// campaign.json, `wearers` of population.json) whose folder is there, else the first there
// (a table kept with --keep fails has no folder for a passing run, a wearer whose start was
// not built none at all).
std::string TableRun(const std::string& dir, const std::string& file, const char* rows_key) {
  const json::Json root = ReadObject(file);
  std::string first;
  int listed = 0;
  for (const json::Json& r : root.value(rows_key, json::Json::array())) {
    if (Text(r, "out").empty()) continue;
    ++listed;
    std::string run_dir = Under(dir, Text(r, "out"));
    if (!IsFile(run_dir + "/summary.json")) continue;
    if (first.empty()) first = run_dir;
    if (r.contains("pass") && r["pass"] == false) return run_dir;
  }
  if (first.empty()) {
    throw report::ReportError(file + ": none of the " + std::to_string(listed) + " runs in '" +
                              rows_key + "' has its folder (summary.json) any more");
  }
  return first;
}

// The run to replay in a comparison's, a campaign's or a population's folder; "" for a run's
// own folder. Throws ReportError naming the file it cannot read.
std::string RunToReplay(const std::string& dir) {
  const std::string kind = report::FolderKind(dir);
  if (kind == "compare") return NominalRun(dir);
  if (kind == "campaign") return TableRun(dir, dir + "/campaign.json", "rows");
  if (kind == "population") return TableRun(dir, dir + "/population.json", "wearers");
  return "";
}

// --report of a comparison's folder: its report.html; three engines: each pair's (the folder
// itself has comparison.md and the pairs' reports)
void WriteCompareReports(const std::string& dir) {
  const json::Json root = ReadObject(dir + "/comparison.json");
  const auto pairs = root.find("pairs");
  if (pairs == root.end() || !pairs->is_array()) {
    report::WriteCompareReport(dir);
    log::Line(log::Level::kInfo) << "halemu view: wrote " << dir << "/report.html";
    return;
  }
  for (const json::Json& p : *pairs) {
    const std::string pair = std::filesystem::path(Under(dir, Text(p, "comparison")))
                                 .parent_path()
                                 .string();
    report::WriteCompareReport(pair);
    log::Line(log::Level::kInfo) << "halemu view: wrote " << pair << "/report.html";
  }
}

}  // namespace

void AddViewCommand(CLI::App& app, CliContext& ctx) {
  struct Args {
    std::string dir;
    std::string bind = "127.0.0.1";
    int port = 8090;
    std::string write;
    double frame_interval_s = 0.02;
    bool report = false;
    OutputMode output;
  };
  auto args = std::make_shared<Args>();
  CLI::App* view = app.add_subcommand(
      "view", "replay a finished run (its folder) in the monitor page with a time slider");
  view->add_option("dir", args->dir,
                   "a run's output folder (summary.json, trace.csv); a comparison's (two or three "
                   "engines): its first engine's nominal run; a campaign's or a population's: "
                   "its first failing run, else its first")
      ->required()
      ->check(CLI::ExistingDirectory);
  view->add_option("--port", args->port, "TCP port to serve the page on (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  view->add_option("--bind", args->bind, "listen address (loopback unless told otherwise)")
      ->capture_default_str();
  view->add_option("--write", args->write,
                   "write the page to this HTML file (self-contained, opens offline) and exit "
                   "(default: serve it)");
  view->add_flag("--report", args->report,
                 "(re)write DIR/report.html from DIR's outputs instead, and exit (a run's, a "
                 "comparison's (three engines: each pair's) or a campaign's folder)");
  view->add_option("--frame-interval", args->frame_interval_s, "replay frame spacing, s")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  AddLogFlags(view, &args->output);

  view->callback([args, &ctx] {
    // --report: the report again (e.g. after a halemu upgrade), of whatever DIR holds
    if (args->report) {
      try {
        const std::string kind = report::FolderKind(args->dir);
        if (kind == "population") {
          throw report::ReportError(args->dir +
                                    ": a population's report.html is written by halemu population "
                                    "(and population merge) from its runs, not by view --report");
        }
        if (kind == "compare") {
          WriteCompareReports(args->dir);
        } else {
          if (kind == "campaign") {
            report::WriteCampaignReport(args->dir);
          } else {
            report::WriteRunReport(args->dir);
          }
          log::Line(log::Level::kInfo) << "halemu view: wrote " << args->dir << "/report.html";
        }
        ctx.exit_code = 0;
      } catch (const report::ReportError& e) {
        log::Line(log::Level::kError) << "halemu view: " << e.what();
        ctx.exit_code = kExitBadInput;
      }
      return;
    }
    // the run's data (bad or missing outputs: exit 2 naming the file); a comparison's or a
    // campaign's folder: one of its runs, said on stderr
    std::string html;
    try {
      std::string run_dir = RunToReplay(args->dir);
      if (!run_dir.empty()) {
        log::Line(log::Level::kInfo, log::Stream::kStderr) << "halemu view: " << report::FolderKind(args->dir) << " folder: replaying "
                  << run_dir << " (another run: halemu view " << args->dir
                  << "/runs/<run>; the folder's report: " << args->dir
            << (IsFile(args->dir + "/report.html") ? "/report.html)" : "/pairs/*/report.html)");
      } else {
        run_dir = args->dir;
      }
      const report::RunFolder run = report::LoadRunFolder(run_dir);
      for (const auto& note : run.notes) log::Line(log::Level::kWarn) << "halemu view: " << note;
      html = report::MonitorHtml(report::ReplayDataJson(run, args->frame_interval_s),
                                 "halemu view: " + run.geometry.scenario);
    } catch (const report::ReportError& e) {
      log::Line(log::Level::kError) << "halemu view: " << e.what();
      ctx.exit_code = kExitBadInput;
      return;
    }
    // a file, or the page served until Ctrl-C
    if (!args->write.empty()) {
      std::ofstream out(args->write, std::ios::binary);
      out << html;
      if (!out) {
        log::Line(log::Level::kError) << "halemu view: cannot write " << args->write;
        ctx.exit_code = kExitBadInput;
        return;
      }
      log::Line(log::Level::kInfo) << "halemu view: wrote " << args->write;
      ctx.exit_code = 0;
      return;
    }
    std::string error;
    const bool ok = report::ServePageUntilSignal(
        args->bind, args->port, html,
        [&](int port) {
          log::Line(log::Level::kInfo) << "halemu view: http://" << args->bind << ":" << port
                                       << "/ (Ctrl-C to stop)";
        },
        &error);
    if (!ok) log::Line(log::Level::kError) << "halemu view: " << error;
    ctx.exit_code = ok ? 0 : kExitBadInput;
  });
}

}  // namespace halemu::emu::cli
