// SPDX-License-Identifier: MIT
#pragma once

#include <string>

namespace halemu::emu::cli {

/// Writes DIR/trace.units.json (TraceColumnUnits(), schema docs/schemas/trace-units.schema.json)
/// via trace.units.json.part and a rename, if DIR holds a trace.csv; removes a stale one
/// otherwise. False and *error (naming the file) if it cannot be written.
bool WriteTraceUnitsFile(const std::string& dir, std::string* error);

}  // namespace halemu::emu::cli
