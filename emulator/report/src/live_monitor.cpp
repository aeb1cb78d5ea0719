// SPDX-License-Identifier: MIT
#include "halemu/emu/report/live_monitor.hpp"

#include <httplib.h>
#include <signal.h>

#include <atomic>
#include <cmath>
#include <ostream>

#include "report_json.hpp"

namespace halemu::emu::report {

namespace {
// SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, which would let a second halemu
// share the port silently (the kernel would split the clients between the two)
void ExclusivePort(httplib::Server* server) {
  // and no favicon: 204 rather than a 404 in the browser's console
  server->Get("/favicon.ico",
              [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  server->set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
}

// listen_after_bind on its own thread; returns once the server runs (stop() before that
// would be lost and the thread never end)
std::thread ListenInBackground(httplib::Server* server) {
  std::thread t([server] { server->listen_after_bind(); });
  for (int i = 0; i < 2000 && !server->is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return t;
}
}  // namespace

std::string MonitorFrameJson(const TraceRow& r, const RunGeometry& g) {
  using json::Number;
  auto arr = [](const std::array<double, 6>& v) {
    return json::NumberArray(std::vector<double>(v.begin(), v.end()), 6);
  };
  // the lateral COP from the sole loads (true pads, and what the shoes measured)
  double true_l = 0, true_r = 0, meas_l = 0, meas_r = 0;
  for (int p = 0; p < 3; ++p) {
    true_l += r.frf_true_N[p];
    true_r += r.frf_true_N[3 + p];
    if (std::isfinite(r.frf_N[p])) meas_l += r.frf_N[p];
    if (std::isfinite(r.frf_N[3 + p])) meas_r += r.frf_N[3 + p];
  }
  constexpr double kMinLoadN = 20.0;
  const bool loaded = true_l + true_r >= kMinLoadN;
  const bool meas_loaded = meas_l + meas_r >= kMinLoadN;
  const json::Json none(nullptr);
  json::Json o = json::Json::object();
  o["t"] = Number(r.t_s, 9);
  o["phase"] = Number(r.phase, 2);  // null while unknown (NaN)
  o["faults"] = Number(std::isnan(r.fault_bits) ? 0.0 : r.fault_bits, 10);
  o["theta"] = arr(r.theta_true_rad);
  o["theta_meas"] = arr(r.theta_meas_rad);
  o["trunk"] = Number(r.trunk_angle_rad, 6);
  o["cop_x"] = loaded ? Number(r.x_cop_true_m, 5) : none;
  o["cop_y"] = loaded ? Number(LateralCop(true_l, true_r, g.foot_y_m), 5) : none;
  o["cop_x_meas"] = meas_loaded ? Number(r.x_cop_meas_m, 5) : none;
  o["cop_y_meas"] = meas_loaded ? Number(LateralCop(meas_l, meas_r, g.foot_y_m), 5) : none;
  o["cop_pct"] = Number(r.cop_pct_true, 5);
  o["cop_pct_meas"] = Number(r.cop_pct, 5);
  o["cop_ref_x"] = Number(r.cop_ref_x_meas_m, 5);
  o["seat"] = Number(r.seat_force_N, 5);
  o["com_x"] = Number(r.com_x_m, 5);
  o["com_z"] = Number(r.com_z_m, 5);
  return json::DumpCompact(o);
}

LiveMonitor::LiveMonitor() = default;

LiveMonitor::~LiveMonitor() { Stop(); }

bool LiveMonitor::Start(const LiveMonitorOptions& options, const RunGeometry& geometry,
                        std::string* error) {
  options_ = options;
  geometry_ = geometry;
  page_ = MonitorHtml(json::DumpCompact({{"schema", "halemu-live/1"},
                                          {"config", GeometryData(geometry)}}),
                      "halemu monitor: " + geometry.scenario);
  server_ = std::make_unique<httplib::Server>();
  ExclusivePort(server_.get());
  // the page
  server_->Get("/", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(page_, "text/html; charset=utf-8");
  });
  // the frames: Server-Sent Events, the newest frame whenever it changes
  server_->Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-cache");
    auto sent = std::make_shared<uint64_t>(0);
    auto done = std::make_shared<bool>(false);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++clients_;
    }
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, sent, done](size_t, httplib::DataSink& sink) {
          std::unique_lock<std::mutex> lock(mutex_);
          changed_.wait_for(lock, std::chrono::milliseconds(500),
                            [&] { return sequence_ != *sent || finished_ || stopping_; });
          if (stopping_ || *done) return false;
          std::string msg;
          if (sequence_ != *sent) {
            *sent = sequence_;
            msg = "event: frame\ndata: " + frame_ + "\n\n";
          } else if (finished_) {
            msg = "event: end\ndata: {}\n\n";
            *done = true;
          } else {
            msg = ": waiting\n\n";
          }
          lock.unlock();
          if (!sink.write(msg.data(), msg.size())) return false;
          if (*done) sink.done();
          return true;
        },
        [this](bool) {
          std::lock_guard<std::mutex> lock(mutex_);
          --clients_;
          changed_.notify_all();
        });
  });
  // bind now, so a busy port is an error of the run's setup
  if (options.port == 0) {
    port_ = server_->bind_to_any_port(options.bind);
  } else {
    port_ = server_->bind_to_port(options.bind, options.port) ? options.port : -1;
  }
  if (port_ < 0) {
    *error = "--monitor: cannot listen on " + options.bind + ":" + std::to_string(options.port) +
             " (port in use, or not an address of this machine): give another port, e.g. "
             "--monitor=8089";
    server_.reset();
    return false;
  }
  thread_ = ListenInBackground(server_.get());
  return true;
}

std::unique_ptr<LiveMonitor> StartLiveMonitor(const LiveMonitorOptions& options,
                                              const Scenario& scenario,
                                              const std::string& firmware_yaml, std::ostream& out) {
  auto monitor = std::make_unique<LiveMonitor>();
  std::string error;
  if (!monitor->Start(options, GeometryOf(scenario, firmware_yaml), &error)) {
    throw ReportError(error);
  }
  out << "halemu: monitor on http://" << options.bind << ":" << monitor->Port() << "/" << std::endl;
  return monitor;
}

void LiveMonitor::Publish(const TraceRow& row) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_publish_ < std::chrono::duration<double>(1.0 / options_.frames_per_s)) return;
  last_publish_ = now;
  std::string frame = MonitorFrameJson(row, geometry_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame_ = std::move(frame);
    ++sequence_;
  }
  changed_.notify_all();
}

void LiveMonitor::Finish(const TraceRow* last_row) {
  if (!server_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_row) {
      frame_ = MonitorFrameJson(*last_row, geometry_);
      ++sequence_;
    }
    finished_ = true;
  }
  changed_.notify_all();
  // the clients get the last frame and the end event (up to 1 s)
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, std::chrono::seconds(1), [&] { return clients_ == 0; });
}

void LiveMonitor::Stop() {
  if (!server_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  server_->stop();
  if (thread_.joinable()) thread_.join();
  server_.reset();
}

namespace {
std::atomic<int> g_view_signal{0};
extern "C" void OnViewSignal(int signo) { g_view_signal.store(signo); }
}  // namespace

bool ServePageUntilSignal(const std::string& bind, int port, const std::string& html,
                          const std::function<void(int)>& on_listening, std::string* error) {
  httplib::Server server;
  ExclusivePort(&server);
  server.Get("/", [&html](const httplib::Request&, httplib::Response& res) {
    res.set_content(html, "text/html; charset=utf-8");
  });
  const int bound =
      port == 0 ? server.bind_to_any_port(bind) : (server.bind_to_port(bind, port) ? port : -1);
  if (bound < 0) {
    *error = "cannot listen on " + bind + ":" + std::to_string(port) +
             " (port in use, or not an address of this machine): give another --port";
    return false;
  }
  // Ctrl-C / SIGTERM stop the server; the watcher polls the flag
  g_view_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = OnViewSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::thread watcher([&server] {
    while (g_view_signal.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    server.stop();
  });
  on_listening(bound);
  server.listen_after_bind();
  g_view_signal.store(SIGTERM);  // the server ended by itself: end the watcher too
  watcher.join();
  return true;
}

}  // namespace halemu::emu::report
