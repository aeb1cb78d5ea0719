// SPDX-License-Identifier: MIT
// The data objects of the compare and campaign reports (docs/report.md): the command's own
// JSON file as written, plus what the page needs from the runs' folders (the nominal runs'
// plotted series, relative links to every run's report.html).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "halemu/emu/report/report.hpp"
#include "report_json.hpp"

namespace halemu::emu::report {

namespace {

namespace fs = std::filesystem;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReportError(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// the command's own file read back with nlohmann-json, errors naming it (line and column)
json::Json LoadJson(const std::string& text, const std::string& path) {
  json::Json n;
  try {
    n = json::Parse(text, path);
  } catch (const json::JsonError& e) {
    throw ReportError(e.what());
  }
  if (!n.is_object()) throw ReportError(path + ": not a JSON object");
  return n;
}

// a scalar member as text (a string as it is, a number or boolean as written)
std::string Scalar(const json::Json& n, const char* key, const std::string& path) {
  const auto it = n.is_object() ? n.find(key) : n.end();
  if (it == n.end() || it->is_null() || it->is_structured()) {
    throw ReportError(path + ": missing key '" + key + "'");
  }
  return it->is_string() ? it->get<std::string>() : it->dump();
}

// `file` relative to `dir` if it exists ("runs/bullet-0/report.html"), else null
json::Json RelativeLinkOrNull(const std::string& dir, const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return nullptr;
  const fs::path rel = fs::path(file).lexically_normal().lexically_relative(
      fs::absolute(dir, ec).lexically_normal());
  return rel.empty() ? file : rel.generic_string();
}

// dir/rel[/file]
std::string Under(const std::string& dir, const std::string& rel, const char* file = nullptr) {
  std::string p = dir;
  p += '/';
  p += rel;
  if (file != nullptr) {
    p += '/';
    p += file;
  }
  return p;
}

bool IsFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

}  // namespace

std::string CompareReportDataJson(const std::string& dir, std::size_t max_points) {
  const std::string path = dir + "/comparison.json";
  const json::Json c = LoadJson(ReadText(path), path);
  const json::Json backends = c.value("backends", json::Json());
  if (!backends.is_array() || backends.size() != 2) {
    throw ReportError(path + ": 'backends' must list two engines");
  }
  const json::Json runs = c.value("runs", json::Json());
  if (!runs.is_array()) throw ReportError(path + ": missing key 'runs'");
  const std::string abs_dir = fs::absolute(dir).lexically_normal().string();
  // every run's own report, relative to the comparison's folder
  json::Json run_items = json::Json::array();
  for (const json::Json& r : runs) {
    const std::string run_dir = Scalar(r, "dir", path);
    const auto perturb = r.find("perturb");
    run_items.push_back(
        {{"id", Scalar(r, "id", path)},
         {"backend", Scalar(r, "backend", path)},
         {"kind", Scalar(r, "kind", path)},
         {"perturb", json::Number(perturb != r.end() && perturb->is_number()
                                      ? perturb->get<double>()
                                      : 0.0,
                                  9)},
         {"report", RelativeLinkOrNull(abs_dir, Under(abs_dir, run_dir, "report.html"))}});
  }
  // each engine's nominal run, plotted on the same axes by the page
  json::Json engines = json::Json::array();
  for (const json::Json& b : backends) {
    const std::string backend = b.is_string() ? b.get<std::string>() : b.dump();
    std::string run_dir;
    for (const json::Json& r : runs) {
      if (Scalar(r, "backend", path) == backend && Scalar(r, "kind", path) == "nominal") {
        run_dir = Scalar(r, "dir", path);
      }
    }
    json::Json e = json::Json::object();
    e["backend"] = backend;
    e["dir"] = run_dir;
    e["report"] = run_dir.empty()
                      ? json::Json(nullptr)
                      : RelativeLinkOrNull(abs_dir, Under(abs_dir, run_dir, "report.html"));
    json::Json data(nullptr);
    std::string error;
    if (run_dir.empty()) {
      error = "no nominal run of ";
      error += backend;
      error += " in ";
      error += path;
    } else {
      try {
        data = ReportData(LoadRunFolder(Under(abs_dir, run_dir)), max_points);
      } catch (const std::exception& ex) {
        error = ex.what();
      }
    }
    e["data"] = std::move(data);
    e["error"] = error.empty() ? json::Json(nullptr) : json::Json(error);
    engines.push_back(std::move(e));
  }
  json::Json doc = json::Json::object();
  doc["schema"] = "halemu-compare-report/1";
  doc["comparison"] = c;
  doc["engines"] = std::move(engines);
  doc["runs"] = std::move(run_items);
  return json::DumpCompact(doc);
}

std::string CampaignReportDataJson(const std::string& dir) {
  const std::string path = dir + "/campaign.json";
  const json::Json c = LoadJson(ReadText(path), path);
  const json::Json rows = c.value("rows", json::Json());
  if (!rows.is_array()) throw ReportError(path + ": missing key 'rows'");
  const std::string abs_dir = fs::absolute(dir).lexically_normal().string();
  // each run's report and log, relative to the campaign's folder (merged shards: wherever
  // their folders are)
  json::Json links = json::Json::object();
  for (const json::Json& r : rows) {
    const std::string out = Scalar(r, "out", path);
    if (out.empty()) {
      links[Scalar(r, "run", path)] = {{"report", nullptr}, {"log", nullptr}};
      continue;
    }
    const std::string run_dir = fs::path(out).is_absolute() ? out : Under(abs_dir, out);
    links[Scalar(r, "run", path)] = {
        {"report", RelativeLinkOrNull(abs_dir, run_dir + "/report.html")},
        {"log", RelativeLinkOrNull(abs_dir, run_dir + ".log")}};
  }
  json::Json doc = json::Json::object();
  doc["schema"] = "halemu-campaign-report/1";
  doc["campaign"] = c;
  doc["links"] = std::move(links);
  return json::DumpCompact(doc);
}

std::string FolderKind(const std::string& dir) {
  if (IsFile(dir + "/comparison.json")) return "compare";
  if (IsFile(dir + "/campaign.json")) return "campaign";
  if (IsFile(dir + "/population.json")) return "population";
  if (IsFile(dir + "/summary.json")) return "run";
  return "";
}

}  // namespace halemu::emu::report
