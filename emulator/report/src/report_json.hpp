// SPDX-License-Identifier: MIT
#pragma once
// The report pages' data objects as nlohmann-json documents (emulator/json), for the report
// code itself: report.hpp's *Json functions are these written as the pages embed them
// (json::DumpCompact: one line, "</" as "<\/").
#include <cstddef>

#include "halemu/emu/json.hpp"
#include "halemu/emu/report/report.hpp"

namespace halemu::emu::report {

/// GeometryJson's document: the pages' `config` object.
json::Json GeometryData(const RunGeometry& geometry);

/// ReportDataJson's document (schema halemu-report/1).
json::Json ReportData(const RunFolder& run, std::size_t max_points);

/// run.summary_json as a document (the file as written). Throws ReportError naming
/// run.dir/summary.json if it is not JSON.
json::Json SummaryData(const RunFolder& run);

}  // namespace halemu::emu::report
