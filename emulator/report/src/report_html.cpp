// SPDX-License-Identifier: MIT
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>

#include "halemu/emu/report/report.hpp"
#include "web_assets.hpp"

namespace halemu::emu::report {

namespace {

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// one page: styles, the data object, the script, all inline (opens offline); with a
// script_src the script is loaded from that file instead
std::string Page(const std::string& title, const char* css, const std::string& data_json,
                 const char* js, const std::string& script_src = "") {
  std::string page;
  page.reserve(data_json.size() + std::strlen(js) + std::strlen(css) + 512);
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  page += "<meta name=\"generator\" content=\"halemu\">\n";
  page += "<title>" + HtmlEscape(title) + "</title>\n<style>\n";
  page += css;
  page += "</style>\n</head>\n<body>\n<div id=\"app\"></div>\n";
  page += "<script id=\"halemu-data\" type=\"application/json\">";
  page += data_json;
  if (!script_src.empty()) {
    page += "</script>\n<script src=\"" + HtmlEscape(script_src) + "\"></script>\n";
    page += "</body>\n</html>\n";
    return page;
  }
  page += "</script>\n<script>\n";
  page += js;
  page += "\n</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace

std::string ReportHtml(const std::string& data_json, const std::string& title) {
  return Page(title, assets::kReportCss, data_json, assets::kReportJs);
}

std::string ReportHtml(const std::string& data_json, const std::string& title,
                       const std::string& script_src) {
  return Page(title, assets::kReportCss, data_json, assets::kReportJs, script_src);
}

const char* ReportScript() { return assets::kReportJs; }

std::string MonitorHtml(const std::string& data_json, const std::string& title) {
  return Page(title, assets::kMonitorCss, data_json, assets::kMonitorJs);
}

std::string CompareReportHtml(const std::string& data_json, const std::string& title) {
  return Page(title, assets::kCompareCss, data_json, assets::kCompareJs);
}

std::string CampaignReportHtml(const std::string& data_json, const std::string& title) {
  return Page(title, assets::kCampaignCss, data_json, assets::kCampaignJs);
}

namespace {

// DIR/report.html complete under its final name or not at all
void WriteReportFile(const std::string& dir, const std::string& html) {
  const std::string part = dir + "/report.html.part";
  {
    std::ofstream out(part, std::ios::binary);
    out << html;
    if (!out) throw ReportError(part + ": cannot write (" + std::strerror(errno) + ")");
  }
  if (std::rename(part.c_str(), (dir + "/report.html").c_str()) != 0) {
    throw ReportError(part + ": cannot rename to report.html (" + std::strerror(errno) + ")");
  }
}

// a writer for the commands: where on out, why not on err, never throws
bool Announce(const std::function<void()>& write, const std::string& dir, std::ostream& out,
              std::ostream& err) {
  try {
    write();
    out << "halemu: report " << dir << "/report.html" << std::endl;
    return true;
  } catch (const std::exception& e) {
    err << "halemu: no report.html: " << e.what() << std::endl;
    return false;
  }
}

// the "name" (campaign) or "scenario" (compare) of the command's JSON file, for the title
std::string TitleField(const std::string& data_json, const std::string& key) {
  const std::string pattern = "\"" + key + "\": \"";
  const std::size_t at = data_json.find(pattern);
  if (at == std::string::npos) return "?";
  const std::size_t begin = at + pattern.size();
  const std::size_t end = data_json.find('"', begin);
  return end == std::string::npos ? "?" : data_json.substr(begin, end - begin);
}

}  // namespace

void WriteRunReport(const std::string& dir) {
  const RunFolder run = LoadRunFolder(dir);
  const std::string title = "halemu report: " + run.geometry.scenario;
  // a shared copy of the script (kSharedScriptEnv), by a path relative to this page
  const char* shared = std::getenv(kSharedScriptEnv);
  std::error_code ec;
  if (shared != nullptr && *shared != '\0' && std::filesystem::is_regular_file(shared, ec)) {
    const std::filesystem::path rel =
        std::filesystem::absolute(shared, ec).lexically_normal().lexically_relative(
            std::filesystem::absolute(dir, ec).lexically_normal());
    if (!rel.empty()) {
      WriteReportFile(dir, ReportHtml(ReportDataJson(run), title, rel.generic_string()));
      return;
    }
  }
  WriteReportFile(dir, ReportHtml(ReportDataJson(run), title));
}

bool WriteRunReport(const std::string& dir, std::ostream& out, std::ostream& err) {
  return Announce([&] { WriteRunReport(dir); }, dir, out, err);
}

void WriteCompareReport(const std::string& dir) {
  const std::string data = CompareReportDataJson(dir);
  WriteReportFile(dir, CompareReportHtml(data, "halemu compare: " + TitleField(data, "scenario")));
}

bool WriteCompareReport(const std::string& dir, std::ostream& out, std::ostream& err) {
  return Announce([&] { WriteCompareReport(dir); }, dir, out, err);
}

void WriteCampaignReport(const std::string& dir) {
  const std::string data = CampaignReportDataJson(dir);
  WriteReportFile(dir, CampaignReportHtml(data, "halemu campaign: " + TitleField(data, "name")));
}

bool WriteCampaignReport(const std::string& dir, std::ostream& out, std::ostream& err) {
  return Announce([&] { WriteCampaignReport(dir); }, dir, out, err);
}

}  // namespace halemu::emu::report
