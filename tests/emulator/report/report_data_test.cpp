// SPDX-License-Identifier: MIT
// The report's data extraction (emulator/report): trace parsing, the min/max envelope, phase
// stretches, the lateral COP, the geometry from a scenario and firmware.yaml, the data objects
// read back with nlohmann-json, the live monitor's frames.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <stdlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "halemu/emu/report/live_monitor.hpp"
#include "halemu/emu/report/report.hpp"
// after Eigen (through the plant headers): httplib's <resolv.h> defines _res, an Eigen name
#include <httplib.h>

namespace halemu::emu::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TraceTable Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseTraceCsv(in, "trace.csv");
}

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const ReportError& e) {
    return e.what();
  }
  return "";
}

TEST(ReportTrace, ParsesColumnsAndEmptyFieldsAsNaN) {
  const TraceTable t = Parse("t,phase,x\n0.001,,1.5\n0.002,2,-3e-3\n");
  ASSERT_EQ(t.names, (std::vector<std::string>{"t", "phase", "x"}));
  ASSERT_EQ(t.Rows(), 2u);
  EXPECT_TRUE(std::isnan((*t.Column("phase"))[0]));
  EXPECT_EQ((*t.Column("phase"))[1], 2.0);
  EXPECT_DOUBLE_EQ((*t.Column("x"))[1], -0.003);
  EXPECT_EQ(t.Column("nope"), nullptr);
}

TEST(ReportTrace, BadInputNamesFileLineAndColumn) {
  EXPECT_NE(ErrorOf("t,x\n0.001,1\n0.002,abc\n").find("trace.csv:3: column 'x': 'abc'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0.001\n").find("trace.csv:2: 1 fields, the header has 2"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0.001,1,2\n").find("trace.csv:2: more than 2 fields"), std::string::npos);
  EXPECT_NE(ErrorOf("time,x\n").find("first column must be 't'"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("empty"), std::string::npos);
}

TEST(ReportEnvelope, KeepsAOnePeriodSpikeAndItsBucket) {
  // 1000 rows of 0 with one spike of 7 at row 613; 100 points = 50 buckets of 20 rows
  std::vector<double> t(1000), v(1000, 0.0);
  for (size_t i = 0; i < t.size(); ++i) t[i] = 0.001 * static_cast<double>(i + 1);
  v[613] = 7.0;
  const Envelope e = EnvelopeDecimate(t, {&v}, 100);
  EXPECT_EQ(e.bucket_rows, 20u);
  ASSERT_EQ(e.t_s.size(), 100u);
  // the spike's bucket is rows 600..619: points 60 (t of row 600) and 61 (t of row 619)
  double peak = 0.0;
  size_t at = 0;
  for (size_t i = 0; i < e.columns[0].size(); ++i) {
    if (e.columns[0][i] > peak) peak = e.columns[0][i], at = i;
  }
  EXPECT_EQ(peak, 7.0);
  EXPECT_TRUE(at == 60 || at == 61) << at;
  EXPECT_DOUBLE_EQ(e.t_s[60], t[600]);
  EXPECT_DOUBLE_EQ(e.t_s[61], t[619]);
}

TEST(ReportEnvelope, ExtremesInTheOrderTheyOccurred) {
  // rising ramp: each bucket min then max; falling: max then min
  std::vector<double> t(100), up(100), down(100);
  for (size_t i = 0; i < 100; ++i) {
    t[i] = static_cast<double>(i);
    up[i] = static_cast<double>(i);
    down[i] = -static_cast<double>(i);
  }
  const Envelope e = EnvelopeDecimate(t, {&up, &down}, 20);  // 10 buckets of 10 rows
  ASSERT_EQ(e.bucket_rows, 10u);
  for (size_t b = 0; b < 10; ++b) {
    EXPECT_EQ(e.columns[0][2 * b], 10.0 * static_cast<double>(b));
    EXPECT_EQ(e.columns[0][2 * b + 1], 10.0 * static_cast<double>(b) + 9.0);
    EXPECT_EQ(e.columns[1][2 * b], -10.0 * static_cast<double>(b));
    EXPECT_EQ(e.columns[1][2 * b + 1], -10.0 * static_cast<double>(b) - 9.0);
  }
}

TEST(ReportEnvelope, ShortTracesUnchangedAndNaNBucketsStayUnknown) {
  std::vector<double> t{1, 2, 3}, v{1, kNaN, 3};
  const Envelope same = EnvelopeDecimate(t, {&v}, 10);
  EXPECT_EQ(same.bucket_rows, 1u);
  EXPECT_EQ(same.t_s, t);
  EXPECT_TRUE(std::isnan(same.columns[0][1]));
  std::vector<double> t8{1, 2, 3, 4, 5, 6, 7, 8}, v8{kNaN, kNaN, kNaN, kNaN, 1, kNaN, 2, 0};
  const Envelope e = EnvelopeDecimate(t8, {&v8}, 4);  // 2 buckets of 4 rows
  EXPECT_TRUE(std::isnan(e.columns[0][0]) && std::isnan(e.columns[0][1]));
  // rows 4..7 = 1, NaN, 2, 0: the max (row 6) came before the min (row 7)
  EXPECT_EQ(e.columns[0][2], 2.0);
  EXPECT_EQ(e.columns[0][3], 0.0);
}

TEST(ReportPhases, StretchesFromThePhaseColumn) {
  const std::vector<double> t{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const std::vector<double> p{kNaN, 0, 0, 1, 1, 2};
  const auto s = PhaseIntervals(t, p);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].phase, -1);
  EXPECT_DOUBLE_EQ(s[0].t0_s, 0.1);
  EXPECT_DOUBLE_EQ(s[0].t1_s, 0.2);
  EXPECT_EQ(s[1].phase, 0);
  EXPECT_DOUBLE_EQ(s[1].t1_s, 0.4);
  EXPECT_EQ(s[2].phase, 1);
  EXPECT_EQ(s[3].phase, 2);
  EXPECT_DOUBLE_EQ(s[3].t0_s, 0.6);
  EXPECT_DOUBLE_EQ(s[3].t1_s, 0.6);
}

TEST(ReportCop, LateralCopIsTheLoadWeightedFootPosition) {
  // feet at +-0.1 m: y = (F_l 0.1 - F_r 0.1) / (F_l + F_r)
  EXPECT_DOUBLE_EQ(LateralCop(300, 300, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(LateralCop(300, 100, 0.1), 0.05);
  EXPECT_DOUBLE_EQ(LateralCop(0, 50, 0.1), -0.1);
  EXPECT_TRUE(std::isnan(LateralCop(0, 0, 0.1)));
}

TEST(ReportGeometry, CopRegionFromFirmwareYamlOrTheDocumentedDefaults) {
  Scenario s;
  s.name = "x";
  s.wearer.mass_kg = 80.0;
  s.suit.power_units[1].torque_limit_Nm = 55.0;
  const RunGeometry d = GeometryOf(s, "");
  EXPECT_NEAR(d.cop_region_m[0], 0.0635, 1e-12);  // 0.10 - 0.0365 (docs/controller.md)
  EXPECT_NEAR(d.cop_region_m[1], 0.154, 1e-12);   // 0.10 + 0.054
  EXPECT_EQ(d.body_mass_kg, 80.0);
  EXPECT_EQ(d.torque_limit_Nm[1], 55.0);
  const RunGeometry g =
      GeometryOf(s, "cop_ref_m: 0.12\nsit_cop_back_m: 0.02\nsit_cop_forth_m: 0.03\n");
  EXPECT_NEAR(g.cop_region_m[0], 0.10, 1e-12);
  EXPECT_NEAR(g.cop_region_m[1], 0.15, 1e-12);
  EXPECT_THROW(GeometryOf(s, "cop_ref_m: [1, 2"), ReportError);
}

RunFolder SyntheticRun(size_t rows) {
  RunFolder run;
  run.dir = "/nowhere";
  run.summary_json =
      "{\"scenario\": \"x\", \"pass\": false, \"failures\": [\"a </script> b\"], \"verdicts\": []}";
  std::ostringstream csv;
  csv << "t,phase,theta_knee_l_true,frf_toe_l_true,frf_toe_r_true,x_cop_true\n";
  for (size_t i = 1; i <= rows; ++i) {
    csv << 0.001 * static_cast<double>(i) << "," << (i < rows / 2 ? "0" : "1") << ","
        << (i == 77 ? 2.0 : 1.0) << ",300,100,0.05\n";
  }
  std::istringstream in(csv.str());
  run.trace = ParseTraceCsv(in, "synthetic");
  run.geometry.foot_y_m = 0.1;
  return run;
}

TEST(ReportData, DataObjectReadsBackWithTheSeriesPhasesAndCopPath) {
  const RunFolder run = SyntheticRun(5000);
  const std::string text = ReportDataJson(run, 1000);
  // nothing can close the <script> element it sits in
  EXPECT_EQ(text.find("</"), std::string::npos);
  nlohmann::json data = nlohmann::json::parse(text);
  EXPECT_EQ(data["schema"].get<std::string>(), "halemu-report/1");
  EXPECT_EQ(data["summary"]["failures"][0].get<std::string>(), "a </script> b");
  nlohmann::json& series = data["series"];
  EXPECT_LE(series["t"].size(), 1000u);
  EXPECT_EQ(series["t"].size(), series["theta_knee_l_true"].size());
  // the one-period knee spike at row 77 survives the envelope
  double peak = 0;
  for (const auto& v : series["theta_knee_l_true"]) peak = std::max(peak, v.get<double>());
  EXPECT_EQ(peak, 2.0);
  EXPECT_EQ(data["meta"]["decimation"]["rows_in"].get<int>(), 5000);
  // phases 0 then 1, the change at row 2500 (t = 2.5 s)
  ASSERT_EQ(data["phases"].size(), 2u);
  EXPECT_NEAR(data["phases"][1]["t0"].get<double>(), 2.5, 1e-9);
  // the COP path: 300 N left, 100 N right, feet at +-0.1 m -> y = 0.05 m
  EXPECT_NEAR(data["cop_path"]["y_true"][0].get<double>(), 0.05, 1e-9);
  EXPECT_NEAR(data["cop_path"]["x_true"][0].get<double>(), 0.05, 1e-9);
}

// The M-L COP per phase (issue 18): phase 0 alternates y = +-0.01 m (mean 0, std 0.01, range
// +-0.01), phase 2 steps from 0.002 to 0.006 m halfway (mean 0.004, std 0.002); rows whose
// feet carry under 20 N are left out (the 0.5 m outliers of phase 2), and the series are
// plotted beside x_cop.
TEST(ReportData, TheMediolateralCopPerPhaseIsItsMeanStdAndRange) {
  RunFolder run;
  run.dir = "/nowhere";
  run.summary_json = "{\"scenario\": \"x\"}";
  std::ostringstream csv;
  csv << "t,phase,frf_toe_l_true,frf_toe_r_true,y_cop_true,y_cop_meas\n";
  for (int i = 1; i <= 400; ++i) {
    const bool first = i <= 200;
    double y = first ? (i % 2 == 0 ? 0.01 : -0.01) : (i <= 300 ? 0.002 : 0.006);
    double load = 200.0;
    if (!first && i % 50 == 0) {
      y = 0.5;  // unloaded: not counted
      load = 5.0;
    }
    csv << 0.001 * i << "," << (first ? 0 : 2) << "," << load << "," << load << "," << y << ","
        << y << "\n";
  }
  std::istringstream in(csv.str());
  run.trace = ParseTraceCsv(in, "synthetic");
  run.geometry.foot_y_m = 0.1;
  const nlohmann::json data = nlohmann::json::parse(ReportDataJson(run, 1000));
  EXPECT_EQ(data["series"]["y_cop_true"].size(), 400u);
  EXPECT_EQ(data["series"]["y_cop_meas"].size(), 400u);
  const nlohmann::json& by = data["ml_cop_by_phase"];
  ASSERT_EQ(by.size(), 2u);
  EXPECT_EQ(by[0]["phase"].get<int>(), 0);
  EXPECT_EQ(by[0]["samples"].get<int>(), 200);
  EXPECT_NEAR(by[0]["mean_m"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(by[0]["std_m"].get<double>(), 0.01, 1e-8);
  EXPECT_NEAR(by[0]["min_m"].get<double>(), -0.01, 1e-9);
  EXPECT_NEAR(by[0]["max_m"].get<double>(), 0.01, 1e-9);
  EXPECT_EQ(by[1]["phase"].get<int>(), 2);
  EXPECT_EQ(by[1]["samples"].get<int>(), 196);  // 200 less the 4 unloaded rows
  EXPECT_NEAR(by[1]["mean_m"].get<double>(), 0.004, 1e-8);
  EXPECT_NEAR(by[1]["std_m"].get<double>(), 0.002, 1e-7);
  EXPECT_NEAR(by[1]["min_m"].get<double>(), 0.002, 1e-9);
  EXPECT_NEAR(by[1]["max_m"].get<double>(), 0.006, 1e-9);
}

// The data object's structure and numbers, checked against the trace itself: undecimated
// (fewer rows than points), every plotted series is its column at 5 significant digits (t at
// 7) in the trace's order, the keys in the order docs/report.md lists them, the summary the
// file's own object.
TEST(ReportData, EverySeriesIsItsTraceColumnAtItsDigits) {
  RunFolder run;
  run.dir = "/nowhere";
  run.summary_json = "{\"scenario\": \"x\", \"pass\": true, \"wall_time_s\": 1.23456789012}";
  std::ostringstream csv;
  csv << "t,phase,theta_knee_l_true,tau_knee_l_cmd,seat_force,unplotted\n";
  for (int i = 1; i <= 200; ++i) {
    csv << 0.001 * i << "," << (i < 100 ? 0 : 2) << "," << std::sin(0.0123456789 * i) << ","
        << (i == 50 ? std::string() : std::to_string(123.456789 * i)) << "," << 1e-7 * i * i
        << ",7\n";
  }
  std::istringstream in(csv.str());
  run.trace = ParseTraceCsv(in, "synthetic");
  nlohmann::ordered_json data = nlohmann::ordered_json::parse(ReportDataJson(run, 1000));
  std::vector<std::string> keys;
  for (const auto& item : data.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"schema", "summary", "meta", "phases", "series",
                                            "cop_path", "ml_cop_by_phase"}));
  EXPECT_EQ(data["summary"], nlohmann::ordered_json::parse(run.summary_json));
  keys.clear();
  for (const auto& item : data["series"].items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"t", "theta_knee_l_true", "tau_knee_l_cmd",
                                            "seat_force"}));
  // %.Ng of the value, read back: the number the page has
  const auto at_digits = [](double v, int digits) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return std::strtod(buf, nullptr);
  };
  for (const std::string& name : keys) {
    const std::vector<double>& column = *run.trace.Column(name);
    const nlohmann::ordered_json& series = data["series"][name];
    ASSERT_EQ(series.size(), column.size()) << name;
    for (size_t i = 0; i < column.size(); ++i) {
      if (std::isnan(column[i])) {
        EXPECT_TRUE(series[i].is_null()) << name << " row " << i;
      } else {
        EXPECT_EQ(series[i].get<double>(), at_digits(column[i], name == "t" ? 7 : 5))
            << name << " row " << i;
      }
    }
  }
  EXPECT_EQ(data["meta"]["decimation"]["rows_in"], 200);
  EXPECT_EQ(data["meta"]["decimation"]["bucket_periods"], 1);
  ASSERT_EQ(data["phases"].size(), 2u);
  EXPECT_EQ(data["phases"][1]["phase"], 2);
  EXPECT_EQ(data["phases"][1]["t0"].get<double>(), at_digits(0.1, 9));
}

TEST(ReportData, ReplayFramesEveryIntervalAndTheLastRow) {
  const RunFolder run = SyntheticRun(1001);
  nlohmann::json data = nlohmann::json::parse(ReplayDataJson(run, 0.02));
  nlohmann::json& t = data["frames"]["t"];
  // rows 0, 20, ..., 1000: 51 frames, the last one the last row
  ASSERT_EQ(t.size(), 51u);
  EXPECT_NEAR(t[1].get<double>() - t[0].get<double>(), 0.02, 1e-9);
  EXPECT_NEAR(t[50].get<double>(), 1.001, 1e-9);
  EXPECT_EQ(data["frames"]["theta"].size(), 6u);
  EXPECT_TRUE(data["config"]["body"]["thigh_length_m"].is_primitive());
}

TEST(ReportHtml, SelfContainedPageWithTheDataInline) {
  const std::string html = ReportHtml("{\"a\":1}", "t <x>");
  EXPECT_NE(html.find("<title>t &lt;x&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<script id=\"halemu-data\" type=\"application/json\">{\"a\":1}</script>"),
            std::string::npos);
  // no external resources: nothing loaded from a URL
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link "), std::string::npos);
  EXPECT_GT(html.size(), 100000u);  // the bundle with ECharts is inline
}

// ---- the compare and campaign reports' data objects ----

class AggregateFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/halemu-aggregate-test-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(root_);
  }
  void Write(const std::string& rel, const std::string& text) {
    const std::filesystem::path p = std::filesystem::path(root_) / rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  // a run folder the report can read: summary.json (scenario file absent: default geometry)
  // and a 3-row trace whose knee goes 1, 2, 3
  void WriteRun(const std::string& rel) {
    Write(rel + "/summary.json",
          "{\"scenario\": \"s\", \"scenario_file\": \"/nowhere.yaml\", \"pass\": true, "
          "\"verdicts\": [], \"events\": []}");
    Write(rel + "/trace.csv", "t,phase,theta_knee_l_true\n0.001,0,1\n0.002,0,2\n0.003,1,3\n");
    Write(rel + "/report.html", "<!DOCTYPE html>");
  }
  std::string root_;
};

constexpr char kComparison[] =
    "{\n  \"halemu_compare\": \"1\",\n  \"scenario\": \"s </script>\",\n"
    "  \"backends\": [\"bullet\", \"ode\"],\n  \"runs\": [\n"
    "    {\"id\": \"bullet-0\", \"backend\": \"bullet\", \"kind\": \"nominal\", \"perturb\": 0, "
    "\"dir\": \"runs/bullet-0\"},\n"
    "    {\"id\": \"bullet-half\", \"backend\": \"bullet\", \"kind\": \"half_step\", \"perturb\": 0, "
    "\"dir\": \"runs/bullet-half\"},\n"
    "    {\"id\": \"ode-0\", \"backend\": \"ode\", \"kind\": \"nominal\", \"perturb\": 0, "
    "\"dir\": \"runs/ode-0\"}\n  ],\n  \"verdicts\": []\n}\n";

TEST_F(AggregateFolder, CompareDataHoldsTheComparisonBothNominalRunsAndRelativeLinks) {
  Write("comparison.json", kComparison);
  WriteRun("runs/bullet-0");
  WriteRun("runs/bullet-half");
  Write("runs/ode-0/halemu.log", "died");  // ode's nominal run left no results
  EXPECT_EQ(FolderKind(root_), "compare");
  const std::string text = CompareReportDataJson(root_);
  EXPECT_EQ(text.find("</"), std::string::npos);
  nlohmann::json d = nlohmann::json::parse(text);
  EXPECT_EQ(d["schema"].get<std::string>(), "halemu-compare-report/1");
  EXPECT_EQ(d["comparison"]["scenario"].get<std::string>(), "s </script>");
  ASSERT_EQ(d["engines"].size(), 2u);
  // bullet's nominal run: its series (the knee as written) and its report, relative
  EXPECT_EQ(d["engines"][0]["backend"].get<std::string>(), "bullet");
  EXPECT_EQ(d["engines"][0]["report"].get<std::string>(), "runs/bullet-0/report.html");
  EXPECT_EQ(d["engines"][0]["data"]["series"]["theta_knee_l_true"][2].get<double>(), 3.0);
  EXPECT_TRUE(d["engines"][0]["error"].is_null());
  // ode's: no data, an error naming the missing file, no report link
  EXPECT_TRUE(d["engines"][1]["data"].is_null());
  EXPECT_NE(d["engines"][1]["error"].get<std::string>().find("runs/ode-0/summary.json"),
            std::string::npos);
  EXPECT_TRUE(d["engines"][1]["report"].is_null());
  // every run, with its report where it has one
  ASSERT_EQ(d["runs"].size(), 3u);
  EXPECT_EQ(d["runs"][1]["report"].get<std::string>(), "runs/bullet-half/report.html");
  EXPECT_TRUE(d["runs"][2]["report"].is_null());
}

TEST_F(AggregateFolder, CompareDataNamesAMissingOrBadComparison) {
  try {
    CompareReportDataJson(root_);
    FAIL() << "no comparison.json accepted";
  } catch (const ReportError& e) {
    EXPECT_NE(std::string(e.what()).find(root_ + "/comparison.json"), std::string::npos);
  }
  Write("comparison.json", "{\"backends\": [\"bullet\"], \"runs\": []}");
  try {
    CompareReportDataJson(root_);
    FAIL() << "one backend accepted";
  } catch (const ReportError& e) {
    EXPECT_NE(std::string(e.what()).find("two engines"), std::string::npos);
  }
}

TEST_F(AggregateFolder, CampaignLinksAreRelativeToTheCampaignAndNullWhereMissing) {
  // a merged campaign: its rows' folders are in the shards' folders next to it
  WriteRun("shard1/runs/r0000");
  Write("shard1/runs/r0000.log", "log");
  Write("shard2/runs/r0001.log", "log");  // a run that left only its log
  Write("merged/campaign.json",
        "{\"name\": \"c\", \"rows\": [\n"
        "  {\"run\": \"r0000\", \"pass\": true, \"out\": \"" + root_ + "/shard1/runs/r0000\"},\n"
        "  {\"run\": \"r0001\", \"pass\": false, \"out\": \"" + root_ + "/shard2/runs/r0001\"},\n"
        "  {\"run\": \"r0002\", \"pass\": false, \"out\": \"\"}\n]}\n");
  EXPECT_EQ(FolderKind(root_ + "/merged"), "campaign");
  nlohmann::json d = nlohmann::json::parse(CampaignReportDataJson(root_ + "/merged"));
  EXPECT_EQ(d["schema"].get<std::string>(), "halemu-campaign-report/1");
  EXPECT_EQ(d["campaign"]["rows"].size(), 3u);
  EXPECT_EQ(d["links"]["r0000"]["report"].get<std::string>(), "../shard1/runs/r0000/report.html");
  EXPECT_EQ(d["links"]["r0000"]["log"].get<std::string>(), "../shard1/runs/r0000.log");
  EXPECT_TRUE(d["links"]["r0001"]["report"].is_null());
  EXPECT_EQ(d["links"]["r0001"]["log"].get<std::string>(), "../shard2/runs/r0001.log");
  EXPECT_TRUE(d["links"]["r0002"]["report"].is_null());
  EXPECT_EQ(FolderKind(root_), "");
}

TEST(ReportHtml, CompareAndCampaignPagesAreSelfContained) {
  for (const std::string& html :
       {CompareReportHtml("{\"b\":2}", "c"), CampaignReportHtml("{\"b\":2}", "k")}) {
    EXPECT_NE(html.find("<script id=\"halemu-data\" type=\"application/json\">{\"b\":2}</script>"),
              std::string::npos);
    EXPECT_EQ(html.find("<script src"), std::string::npos);
    EXPECT_EQ(html.find("<link "), std::string::npos);
    EXPECT_GT(html.size(), 100000u);
  }
  EXPECT_NE(CompareReportHtml("{}", "c").find("renderCompareReport"), std::string::npos);
  EXPECT_NE(CampaignReportHtml("{}", "k").find("renderCampaignReport"), std::string::npos);
}

TraceRow Row() {
  TraceRow r;
  r.t_s = 1.25;
  r.phase = 2;
  r.fault_bits = 4294967295.0;
  r.theta_true_rad = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  r.frf_true_N = {100, 100, 100, 50, 50, 0};  // left 300 N, right 100 N
  r.frf_N = {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  r.x_cop_true_m = 0.07;
  return r;
}

TEST(ReportMonitor, FrameCarriesTheTruthAndTheLateralCop) {
  RunGeometry g;
  g.foot_y_m = 0.1;
  nlohmann::json f = nlohmann::json::parse(MonitorFrameJson(Row(), g));
  EXPECT_DOUBLE_EQ(f["t"].get<double>(), 1.25);
  EXPECT_EQ(f["phase"].get<int>(), 2);
  EXPECT_EQ(f["faults"].get<uint64_t>(), 4294967295u);
  EXPECT_DOUBLE_EQ(f["theta"][1].get<double>(), 0.2);
  EXPECT_NEAR(f["cop_y"].get<double>(), 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(f["cop_x"].get<double>(), 0.07);
  // the shoes measured nothing yet: no firmware COP dot
  EXPECT_TRUE(f["cop_y_meas"].is_null());
}

TEST(ReportMonitor, ServesThePageAndTheNewestFrameReadOnly) {
  LiveMonitor monitor;
  LiveMonitorOptions options;
  options.port = 0;
  RunGeometry g;
  g.scenario = "unit";
  std::string error;
  ASSERT_TRUE(monitor.Start(options, g, &error)) << error;
  monitor.Publish(Row());
  httplib::Client client("127.0.0.1", monitor.Port());
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("halemu-live/1"), std::string::npos);
  // the event stream's first frame is the published row
  std::string events;
  auto res = client.Get("/events", [&](const char* data, size_t n) {
    events.append(data, n);
    return events.find("\n\n") == std::string::npos;  // stop after the first event
  });
  EXPECT_NE(events.find("event: frame\ndata: {\"t\":1.25,"), std::string::npos) << events;
  // nothing but GET: the page cannot command anything
  auto post = client.Post("/", "x", "text/plain");
  ASSERT_TRUE(post);
  EXPECT_NE(post->status, 200);
  monitor.Finish(nullptr);
  monitor.Stop();
}

TEST(ReportMonitor, BusyPortIsAClearError) {
  LiveMonitor first, second;
  LiveMonitorOptions options;
  options.port = 0;
  std::string error;
  ASSERT_TRUE(first.Start(options, RunGeometry{}, &error));
  options.port = first.Port();
  EXPECT_FALSE(second.Start(options, RunGeometry{}, &error));
  EXPECT_NE(error.find("127.0.0.1:" + std::to_string(first.Port())), std::string::npos) << error;
}

}  // namespace
}  // namespace halemu::emu::report
