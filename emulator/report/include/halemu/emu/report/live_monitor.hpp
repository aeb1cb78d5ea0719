// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>

#include "halemu/emu/recorder.hpp"
#include "halemu/emu/report/report.hpp"

namespace httplib {
class Server;
}

/// The live patient monitor of `halemu run --monitor[=PORT]` (docs/report.md): a small HTTP
/// server (cpp-httplib) on its own threads serving the monitor page at / and the run's
/// frames as Server-Sent Events at /events. Read-only: it answers GET only and never
/// touches the run; the run thread only hands it the newest trace row.
namespace halemu::emu::report {

/// Where and how often.
struct LiveMonitorOptions {
  std::string bind = "127.0.0.1";  ///< listen address; loopback unless told otherwise
  int port = 8088;                 ///< TCP port, 0 = any free port (see Port())
  double frames_per_s = 30.0;      ///< at most this many frames to the clients (wall clock)
};

/// One frame of the monitor as JSON: t, phase, faults, theta (6, true, rad), theta_meas,
/// trunk, cop_x / cop_y (true, m; null when the feet carry < 20 N), cop_x_meas / cop_y_meas
/// (the firmware's A-P COP, the devices' lateral), cop_pct, cop_pct_meas, cop_ref_x, seat,
/// com_x, com_z.
std::string MonitorFrameJson(const TraceRow& row, const RunGeometry& geometry);

/// The server. Start() binds or fails; Publish() is cheap and never blocks on a client.
class LiveMonitor {
 public:
  LiveMonitor();
  ~LiveMonitor();  ///< Stop()
  LiveMonitor(const LiveMonitor&) = delete;
  LiveMonitor& operator=(const LiveMonitor&) = delete;

  /// Serves the live page for this geometry. False with *error (address, port, why) if the
  /// address cannot be bound.
  bool Start(const LiveMonitorOptions& options, const RunGeometry& geometry, std::string* error);
  /// The port listened on (after Start).
  int Port() const { return port_; }
  /// The row of the period just recorded: kept as the newest frame if the last one went
  /// out at least 1 / frames_per_s ago (wall clock), else ignored.
  void Publish(const TraceRow& row);
  /// The run is over: the last row goes out, then an `end` event; clients get up to 1 s.
  void Finish(const TraceRow* last_row);
  /// Stops serving (idempotent).
  void Stop();

 private:
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  RunGeometry geometry_;
  LiveMonitorOptions options_;
  int port_ = -1;
  std::string page_;
  // the newest frame, guarded by mutex_
  std::mutex mutex_;
  std::condition_variable changed_;
  std::string frame_;
  uint64_t sequence_ = 0;
  bool finished_ = false;
  bool stopping_ = false;
  int clients_ = 0;
  std::chrono::steady_clock::time_point last_publish_{};
};

/// For `halemu run --monitor`: a started monitor for this scenario and firmware.yaml text,
/// its URL printed on `out`. Throws ReportError (address, port, why) if it cannot listen.
std::unique_ptr<LiveMonitor> StartLiveMonitor(const LiveMonitorOptions& options,
                                              const Scenario& scenario,
                                              const std::string& firmware_yaml, std::ostream& out);

/// Serves one page at / (GET only) on bind:port until SIGINT or SIGTERM (`halemu view`).
/// Calls on_listening(port) once listening (port 0 = any free port). Returns false with
/// *error if the address cannot be bound, true after a signal ended it.
bool ServePageUntilSignal(const std::string& bind, int port, const std::string& html,
                          const std::function<void(int)>& on_listening, std::string* error);

}  // namespace halemu::emu::report
