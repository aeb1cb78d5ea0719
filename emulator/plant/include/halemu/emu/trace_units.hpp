// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

/// What each column of trace.csv means physically: unit, frame, sign, where it comes from.
/// Written next to every trace as trace.units.json (docs/outputs.md); the table is keyed by the
/// column names of TraceCsvHeader() (recorder.hpp), which it must cover exactly
/// (tests/emulator/schema_check.py holds the two equal on a real run).
namespace halemu::emu {

/// One column of trace.csv.
struct TraceColumnUnit {
  std::string column;  ///< the trace.csv header name, e.g. "theta_knee_l_true"
  std::string unit;    ///< SI unit ("rad", "N m", "m/s^2"), "1" dimensionless, "%", "enum", "bits"
  std::string frame;   ///< the frame the value is expressed in
  std::string sign;    ///< what a positive value means
  std::string source;  ///< "truth" (physics), "device" (a device model's output), "firmware"
                       ///< (its telemetry), "bus" (timing model), "run" (the clock)
  std::string description;  ///< one line
};

/// Every column of trace.csv, in header order.
std::vector<TraceColumnUnit> TraceColumnUnits();

}  // namespace halemu::emu
