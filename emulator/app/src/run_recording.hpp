// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "halemu/bridge/frame.hpp"
#include "halemu/emu/recorder.hpp"

/// The output writers of `halemu run` that grow as the run goes (docs/outputs.md): trace.csv
/// (one row per control period) and can.log (every frame on the bus, candump -l format),
/// written to .part files and renamed only when complete, so an earlier or a broken run can
/// never pass for this one.
namespace halemu::emu::run {

/// trace.csv and can.log of one run.
class RunRecording {
 public:
  RunRecording() = default;
  ~RunRecording();  ///< closes the files (the .part files stay: Finish or RemovePartial first)
  RunRecording(const RunRecording&) = delete;
  RunRecording& operator=(const RunRecording&) = delete;

  /// Opens trace.csv.part and can.log.part in `dir` (recording = false: a long soak, the rows
  /// and frames go to /dev/null) and writes trace.csv's header. False if either cannot be
  /// opened.
  bool Open(const std::string& dir, bool recording);
  /// One frame as a can.log line on interface `iface`, at its own time stamp.
  void Frame(const bridge::Frame& frame, const std::string& iface);
  /// One trace.csv row; both files are flushed every kFlushEveryRows rows.
  void Row(const TraceRow& row);
  /// trace.csv rows written.
  uint64_t Rows() const { return rows_; }
  /// Closes both files and, when recording, gives them their final names.
  void Finish();
  /// Closes both files and removes the .part files (bad input: nothing looks like a result).
  void RemovePartial();

  /// Rows between two flushes of both files (the buffers hold that many periods).
  static constexpr uint64_t kFlushEveryRows = 250;

 private:
  void Close();

  std::string dir_;
  bool recording_ = true;
  std::FILE* trace_ = nullptr;
  std::FILE* can_log_ = nullptr;
  std::vector<char> trace_buffer_, can_buffer_;  // stdio buffers of trace_ and can_log_
  uint64_t rows_ = 0;
};

}  // namespace halemu::emu::run
