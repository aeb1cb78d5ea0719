// SPDX-License-Identifier: MIT
#pragma once

#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "halemu/bridge/frame.hpp"
#include "halemu/emu/recorder.hpp"

/// The output writers of `halemu run` that grow as the run goes (docs/outputs.md): trace.csv
/// (one row per control period) and can.log (every frame on the bus, candump -l format),
/// written to .part files and renamed only when complete, so an earlier or a broken run can
/// never pass for this one. The loop only copies the binary records (a TraceRow, a Frame);
/// a writer thread formats and writes them, kFlushEveryRows periods at a time, so no text
/// is formatted on the lockstep period (docs/performance.md).
namespace halemu::emu::run {

/// trace.csv and can.log of one run.
class RunRecording {
 public:
  RunRecording() = default;
  ~RunRecording();  ///< stops the writer, closes the files (the .part files stay)
  RunRecording(const RunRecording&) = delete;
  RunRecording& operator=(const RunRecording&) = delete;

  /// Opens trace.csv.part and can.log.part in `dir`, writes trace.csv's header and starts the
  /// writer; can.log names the interface `can_iface`. recording = false (a long soak): no
  /// file is written, the rows and frames are only counted. False if a file cannot be opened.
  bool Open(const std::string& dir, bool recording, const std::string& can_iface);
  /// One frame for can.log, at its own time stamp.
  void Frame(const bridge::Frame& frame);
  /// One trace.csv row; every kFlushEveryRows rows the batch goes to the writer, which writes
  /// and flushes both files.
  void Row(const TraceRow& row);
  /// trace.csv rows taken.
  uint64_t Rows() const { return rows_; }
  /// Waits until everything handed to the writer is written and flushed.
  void Sync();
  /// Writes what is left, closes both files and, when recording, gives them their final
  /// names.
  void Finish();
  /// Closes both files and removes the .part files (bad input: nothing looks like a result).
  void RemovePartial();

  /// Rows per batch handed to the writer (the files are flushed after each).
  static constexpr uint64_t kFlushEveryRows = 250;

 private:
  struct Batch {
    std::vector<TraceRow> rows;
    std::vector<bridge::Frame> frames;
  };
  void HandOff();
  void WriterLoop();
  void Write(const Batch& batch);
  void Stop();
  void Close();

  std::string dir_;
  std::string iface_;
  bool recording_ = true;
  std::FILE* trace_ = nullptr;
  std::FILE* can_log_ = nullptr;
  std::vector<char> trace_buffer_, can_buffer_;  // stdio buffers of trace_ and can_log_
  uint64_t rows_ = 0;
  Batch filling_;  // the loop's
  // the writer's: batches handed over and not yet written (the loop never waits for the
  // writer: a writer stalled by a loaded host only lets this queue grow), and written ones
  // for reuse
  std::thread writer_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Batch> queue_;
  std::vector<Batch> spare_;
  bool busy_ = false;  // the writer is writing a batch taken from queue_
  bool stop_ = false;
};

}  // namespace halemu::emu::run
