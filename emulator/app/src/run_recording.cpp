// SPDX-License-Identifier: MIT
#include "run_recording.hpp"

#include <stdio.h>

#include <utility>

namespace halemu::emu::run {

RunRecording::~RunRecording() {
  Stop();
  Close();
}

bool RunRecording::Open(const std::string& dir, bool recording, const std::string& can_iface) {
  dir_ = dir;
  iface_ = can_iface;
  recording_ = recording;
  rows_ = 0;
  if (!recording) return true;  // --no-recording (a long soak): the summary says so
  trace_ = std::fopen((dir + "/trace.csv.part").c_str(), "w");
  can_log_ = std::fopen((dir + "/can.log.part").c_str(), "w");
  if (!trace_ || !can_log_) return false;
  // buffers that hold a batch: a write per flush, not per 4 kB (glibc ignores the size
  // without a buffer of ours)
  trace_buffer_.resize(1 << 18);
  can_buffer_.resize(1 << 18);
  std::setvbuf(trace_, trace_buffer_.data(), _IOFBF, trace_buffer_.size());
  std::setvbuf(can_log_, can_buffer_.data(), _IOFBF, can_buffer_.size());
  std::fprintf(trace_, "%s\n", TraceCsvHeader().c_str());
  // room for a batch on both sides: no allocation on the period after the first batches
  filling_.rows.reserve(kFlushEveryRows);
  filling_.frames.reserve(kFlushEveryRows * 32);
  stop_ = false;
  writer_ = std::thread([this] { WriterLoop(); });
  return true;
}

void RunRecording::Frame(const bridge::Frame& frame) {
  if (!recording_ || !can_log_) return;
  filling_.frames.push_back(frame);
}

void RunRecording::Row(const TraceRow& row) {
  ++rows_;
  if (!recording_ || !trace_) return;
  filling_.rows.push_back(row);
  if (rows_ % kFlushEveryRows == 0) HandOff();
}

void RunRecording::HandOff() {
  if (!writer_.joinable()) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  queue_.push_back(std::move(filling_));
  if (spare_.empty()) {
    filling_ = Batch{};
    filling_.rows.reserve(kFlushEveryRows);
    filling_.frames.reserve(kFlushEveryRows * 32);
  } else {
    filling_ = std::move(spare_.back());
    spare_.pop_back();
  }
  cv_.notify_all();
}

void RunRecording::WriterLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return !queue_.empty() || stop_; });
    if (!queue_.empty()) {
      Batch batch = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
      lock.unlock();
      Write(batch);
      batch.rows.clear();
      batch.frames.clear();
      lock.lock();
      spare_.push_back(std::move(batch));
      busy_ = false;
      cv_.notify_all();
      continue;
    }
    if (stop_) return;
  }
}

void RunRecording::Write(const Batch& batch) {
  // one thread writes the files at a time (the writer, or Finish after it ended): stdio's
  // unlocked calls, and no printf format to parse per can.log line
  for (const TraceRow& row : batch.rows) {
    const std::string line = TraceCsvLine(row);
    fwrite_unlocked(line.data(), 1, line.size(), trace_);
    putc_unlocked('\n', trace_);
  }
  for (const bridge::Frame& f : batch.frames) {
    const std::string line = bridge::FormatCandumpLine(f, iface_);
    fwrite_unlocked(line.data(), 1, line.size(), can_log_);
    putc_unlocked('\n', can_log_);
  }
  std::fflush(trace_);
  std::fflush(can_log_);
}

void RunRecording::Sync() {
  if (!writer_.joinable()) return;
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

void RunRecording::Stop() {
  if (!writer_.joinable()) return;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
    stop_ = true;
    cv_.notify_all();
  }
  writer_.join();
}

void RunRecording::Close() {
  if (trace_) std::fclose(trace_);
  if (can_log_) std::fclose(can_log_);
  trace_ = can_log_ = nullptr;
}

void RunRecording::Finish() {
  Stop();
  const bool open = trace_ != nullptr;
  if (open) Write(filling_);  // the rows and frames since the last batch
  filling_.rows.clear();
  filling_.frames.clear();
  Close();
  if (!open || !recording_) return;
  std::rename((dir_ + "/trace.csv.part").c_str(), (dir_ + "/trace.csv").c_str());
  std::rename((dir_ + "/can.log.part").c_str(), (dir_ + "/can.log").c_str());
}

void RunRecording::RemovePartial() {
  Stop();
  Close();
  if (dir_.empty()) return;
  std::remove((dir_ + "/trace.csv.part").c_str());
  std::remove((dir_ + "/can.log.part").c_str());
}

}  // namespace halemu::emu::run
