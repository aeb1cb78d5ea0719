// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstddef>
#include <istream>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "halemu/emu/scenario.hpp"

/// What people look at (docs/report.md): the run report (report.html), the replay viewer
/// (`halemu view`) and the live patient monitor's page. This part extracts the data from a
/// run's outputs (docs/outputs.md) and writes it, as one JSON data object, into pages whose
/// script (web/, bundled at build time) draws it. Nothing here reads a clock.
namespace halemu::emu::report {

/// Bad or missing run output; the message names the file (and line, column).
class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// trace.csv in memory: one vector per column, NaN for an empty field.
struct TraceTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  ///< columns[i] belongs to names[i]
  /// Number of rows.
  std::size_t Rows() const { return columns.empty() ? 0 : columns[0].size(); }
  /// The column of this name, or nullptr.
  const std::vector<double>* Column(std::string_view name) const;
};

/// Parses trace.csv text (header line, then rows of numbers; an empty field is NaN).
/// Throws ReportError naming `source`, the line and the column on a malformed field or a
/// row with the wrong number of fields; a missing `t` column is an error too.
TraceTable ParseTraceCsv(std::istream& in, const std::string& source);
/// Reads and parses a trace file; throws ReportError naming the path.
TraceTable ReadTraceCsv(const std::string& path);

/// A min/max envelope of some columns: the rows are cut into buckets of `bucket_rows`
/// consecutive rows; each bucket gives two points, at its first and its last time stamp,
/// holding each column's minimum and maximum in the order they occurred (so a one-period
/// spike survives and a ramp stays a ramp). bucket_rows = 1: the rows unchanged.
struct Envelope {
  std::size_t bucket_rows = 1;
  std::vector<double> t_s;
  std::vector<std::vector<double>> columns;  ///< in the order requested
};

/// The envelope of `columns` (each the length of t_s) in at most `max_points` points
/// (>= 2); NaN entries are skipped (a bucket of NaN only gives NaN).
Envelope EnvelopeDecimate(const std::vector<double>& t_s,
                          const std::vector<const std::vector<double>*>& columns,
                          std::size_t max_points);

/// One stretch of a firmware phase (TELEMETRY_STATE.PHASE as recorded in trace.csv).
struct PhaseInterval {
  int phase = -1;  ///< 0 sitting .. 4 seating; -1 no telemetry yet (empty field)
  double t0_s = 0.0;
  double t1_s = 0.0;  ///< the next stretch's start (the last one: the last row's t)
};

/// The stretches of constant phase, in time order, covering t_s[0] .. t_s.back().
std::vector<PhaseInterval> PhaseIntervals(const std::vector<double>& t_s,
                                          const std::vector<double>& phase);

/// Medio-lateral COP (y, left positive, m) of two feet whose centres are at +foot_y_m
/// (left) and -foot_y_m (right), from each sole's load: NaN if the total is not positive.
double LateralCop(double left_load_N, double right_load_N, double foot_y_m);

/// The geometry and limits the pages draw: the body, the chair, the power units' ratings,
/// the COP reference region, the pass range.
struct RunGeometry {
  std::string scenario;
  double body_mass_kg = 68.0;  ///< the wearer without the suit (torques are normalised by it)
  double height_m = 1.60;
  double thigh_length_m = 0.392, shank_length_m = 0.394;
  double trunk_length_m = 0.461;  ///< hip joint to shoulder (Winter 2009: 0.288 H)
  double head_radius_m = 0.10;
  double ankle_height_m = 0.0774;
  double foot_length_m = 0.24, foot_width_m = 0.09;
  double foot_y_m = 0.088;  ///< lateral offset of each foot's centre line (the hip half width)
  std::array<double, 3> pad_x_m{0.18, 0.13, -0.05};  ///< toe, ball, heel from the ankle axis
  std::array<double, 6> torque_limit_Nm{70, 60, 40, 70, 60, 40};  ///< index side * 3 + joint
  bool chair_present = true;
  double chair_height_m = 0.45, chair_front_edge_x_m = -0.08, chair_depth_m = 0.44;
  /// The firmware's COP reference region, m from the ankle axis: cop_ref_m - sit_cop_back_m
  /// .. cop_ref_m + sit_cop_forth_m from firmware.yaml (defaults of docs/controller.md).
  std::array<double, 2> cop_region_m{0.0635, 0.154};
  std::optional<std::array<double, 2>> cop_pct_within;  ///< pass range of the true COP, %
};

/// The geometry of a scenario run with this firmware configuration (firmware.yaml text,
/// may be empty: the firmware's documented defaults). Throws ReportError on a YAML error.
RunGeometry GeometryOf(const Scenario& scenario, const std::string& firmware_yaml);

/// The geometry as the pages' JSON `config` object (docs/report.md).
std::string GeometryJson(const RunGeometry& geometry);

/// Everything a run left, read back: summary.json (text, as written), trace.csv, and the
/// geometry from the scenario file named in summary.json and firmware.yaml.
struct RunFolder {
  std::string dir;
  std::string summary_json;
  TraceTable trace;
  RunGeometry geometry;
  std::vector<std::string> notes;  ///< what could not be read (the defaults were used)
};

/// Reads a run's folder. Throws ReportError naming the file if summary.json or trace.csv
/// is missing or malformed; a scenario or firmware.yaml that cannot be read gives the
/// default geometry and a note.
RunFolder LoadRunFolder(const std::string& dir);

/// The report's data object (docs/report.md): summary, meta (geometry, decimation), phases,
/// series (the envelope of the plotted columns in at most max_points points), cop_path.
std::string ReportDataJson(const RunFolder& run, std::size_t max_points = 6000);

/// The replay's data object: config (geometry) and frames (one every frame_interval_s).
std::string ReplayDataJson(const RunFolder& run, double frame_interval_s = 0.02);

/// The run report page: self-contained HTML (styles, script and data inline).
std::string ReportHtml(const std::string& data_json, const std::string& title);
/// The run report page with its script loaded from `script_src` (a URL relative to the
/// page, e.g. "../../assets/report.js") instead of inline: the pages of many runs share one
/// copy of the script (ReportScript) that way.
std::string ReportHtml(const std::string& data_json, const std::string& title,
                       const std::string& script_src);
/// The run report's script, the bundle ReportHtml inlines.
const char* ReportScript();
/// When this environment variable names an existing file (ReportScript written to it),
/// WriteRunReport's page loads its script from that file, by a path relative to the page,
/// instead of inlining its own copy. `halemu campaign` sets it for its runs.
inline constexpr char kSharedScriptEnv[] = "HALEMU_REPORT_SCRIPT";
/// The monitor page (live when the data object has only `config`, replay with `frames`).
std::string MonitorHtml(const std::string& data_json, const std::string& title);

/// Writes DIR/report.html from DIR's outputs (via report.html.part, renamed when complete).
/// Throws ReportError naming the file.
void WriteRunReport(const std::string& dir);
/// WriteRunReport for `halemu run`: says where on `out`, or why not on `err`; never throws
/// (a report that cannot be made leaves the run's result as it is). True if written.
bool WriteRunReport(const std::string& dir, std::ostream& out, std::ostream& err);

// ---- the reports of `halemu compare` and `halemu campaign` (docs/report.md) ----

/// The compare report's data object (schema `halemu-compare-report/1`): `comparison`
/// (DIR/comparison.json as written), `engines` (per backend, in comparison.json's order:
/// `backend`, `dir` and `report` relative to DIR, `data` = the nominal run's ReportDataJson in
/// at most max_points points, or null with `error` when that run cannot be read) and `runs`
/// (every run's `id`, `backend`, `kind`, `perturb`, `report`: its report.html relative to DIR,
/// null if it has none). Throws ReportError naming DIR/comparison.json if that is missing or
/// malformed.
std::string CompareReportDataJson(const std::string& dir, std::size_t max_points = 3000);

/// The campaign report's data object (schema `halemu-campaign-report/1`): `campaign`
/// (DIR/campaign.json as written) and `links` (per run id: `report` and `log` relative to
/// DIR, null where the file does not exist). Throws ReportError naming DIR/campaign.json.
std::string CampaignReportDataJson(const std::string& dir);

/// The compare report page (self-contained, like ReportHtml).
std::string CompareReportHtml(const std::string& data_json, const std::string& title);
/// The campaign report page (self-contained, like ReportHtml).
std::string CampaignReportHtml(const std::string& data_json, const std::string& title);

/// Writes DIR/report.html of a comparison (from DIR/comparison.json and its runs' folders),
/// via report.html.part. Throws ReportError naming the file.
void WriteCompareReport(const std::string& dir);
/// Writes DIR/report.html of a campaign (from DIR/campaign.json). Throws ReportError.
void WriteCampaignReport(const std::string& dir);
/// The two for the commands: say where on `out`, or why not on `err`; never throw; true if
/// written.
bool WriteCompareReport(const std::string& dir, std::ostream& out, std::ostream& err);
bool WriteCampaignReport(const std::string& dir, std::ostream& out, std::ostream& err);
/// Which report DIR holds the outputs for: "run" (summary.json), "compare"
/// (comparison.json, of two or three engines), "campaign" (campaign.json), "population"
/// (population.json), "" (none of them).
std::string FolderKind(const std::string& dir);

}  // namespace halemu::emu::report
