// SPDX-License-Identifier: MIT
#include "run_recording.hpp"

namespace halemu::emu::run {

RunRecording::~RunRecording() { Close(); }

bool RunRecording::Open(const std::string& dir, bool recording) {
  dir_ = dir;
  recording_ = recording;
  rows_ = 0;
  // --no-recording (a long soak): the rows and frames go nowhere, the summary says so
  trace_ = std::fopen(recording ? (dir + "/trace.csv.part").c_str() : "/dev/null", "w");
  can_log_ = std::fopen(recording ? (dir + "/can.log.part").c_str() : "/dev/null", "w");
  if (!trace_ || !can_log_) return false;
  // buffers that hold the periods between two flushes: a write per flush, not per 4 kB
  // (glibc ignores the size without a buffer of ours)
  trace_buffer_.resize(1 << 18);
  can_buffer_.resize(1 << 18);
  std::setvbuf(trace_, trace_buffer_.data(), _IOFBF, trace_buffer_.size());
  std::setvbuf(can_log_, can_buffer_.data(), _IOFBF, can_buffer_.size());
  std::fprintf(trace_, "%s\n", TraceCsvHeader().c_str());
  return true;
}

void RunRecording::Frame(const bridge::Frame& frame, const std::string& iface) {
  if (!can_log_) return;
  std::fprintf(can_log_, "%s\n", bridge::FormatCandumpLine(frame, iface).c_str());
}

void RunRecording::Row(const TraceRow& row) {
  if (!trace_) return;
  const std::string line = TraceCsvLine(row);
  std::fwrite(line.data(), 1, line.size(), trace_);
  std::fputc('\n', trace_);
  ++rows_;
  if (rows_ % kFlushEveryRows == 0) {
    std::fflush(trace_);
    std::fflush(can_log_);
  }
}

void RunRecording::Close() {
  if (trace_) std::fclose(trace_);
  if (can_log_) std::fclose(can_log_);
  trace_ = can_log_ = nullptr;
}

void RunRecording::Finish() {
  const bool open = trace_ != nullptr;
  Close();
  if (!open || !recording_) return;
  std::rename((dir_ + "/trace.csv.part").c_str(), (dir_ + "/trace.csv").c_str());
  std::rename((dir_ + "/can.log.part").c_str(), (dir_ + "/can.log").c_str());
}

void RunRecording::RemovePartial() {
  Close();
  if (dir_.empty()) return;
  std::remove((dir_ + "/trace.csv.part").c_str());
  std::remove((dir_ + "/can.log.part").c_str());
}

}  // namespace halemu::emu::run
