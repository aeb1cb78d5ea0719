// SPDX-License-Identifier: MIT
#include "halemu/bridge/userspace_bus.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

#include "internal.hpp"

namespace halemu::bridge {
namespace {

// One frame per SOCK_SEQPACKET packet.
struct WireFrame {
  uint32_t magic;
  uint32_t id;
  uint8_t flags;
  uint8_t len;
  uint8_t reserved[6];
  uint64_t t_us;
  uint8_t data[kFdMaxLen];
};
static_assert(sizeof(WireFrame) == 88, "wire format is fixed");
constexpr uint32_t kWireMagic = 0x314C4148;  // "HAL1"
constexpr size_t kBatch = 64;

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

void ToWire(const Frame& f, WireFrame* w) {
  std::memset(w, 0, sizeof *w);
  w->magic = kWireMagic;
  w->id = f.id;
  w->flags = f.flags;
  w->len = f.len;
  w->t_us = f.t_us;
  std::memcpy(w->data, f.data, f.len > kFdMaxLen ? kFdMaxLen : f.len);
}

bool FromWire(const WireFrame& w, size_t bytes, Frame* f) {
  if (bytes != sizeof(WireFrame) || w.magic != kWireMagic || w.len > kFdMaxLen) return false;
  *f = Frame{};
  f->id = w.id;
  f->flags = w.flags;
  f->len = w.len;
  f->t_us = w.t_us;
  std::memcpy(f->data, w.data, w.len);
  return true;
}

bool MakeAddress(const std::string& path, sockaddr_un* addr, std::string* error) {
  std::memset(addr, 0, sizeof *addr);
  addr->sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(addr->sun_path)) {
    *error = "userspace bus: socket path '" + path + "' must have 1.." +
             std::to_string(sizeof(addr->sun_path) - 1) + " characters";
    return false;
  }
  std::memcpy(addr->sun_path, path.c_str(), path.size());
  return true;
}

// ---- a member's port ----

class UserspacePort final : public Port {
 public:
  UserspacePort(int fd, std::string path, PortOptions options)
      : fd_(fd), path_(std::move(path)), options_(std::move(options)) {}
  ~UserspacePort() override { close(fd_); }

  PortStatus Send(const Frame& frame) override {
    size_t sent = 0;
    return SendBatch(&frame, 1, &sent);
  }

  PortStatus SendBatch(const Frame* frames, size_t count, size_t* sent) override {
    *sent = 0;
    while (*sent < count) {
      WireFrame wire[kBatch];
      iovec iov[kBatch];
      mmsghdr msgs[kBatch];
      size_t n = 0;
      PortStatus stop = PortStatus::kOk;
      for (; n < kBatch && *sent + n < count; ++n) {
        const Frame& f = frames[*sent + n];
        const std::string problem = ValidateFrame(f);
        if (!problem.empty()) {
          last_error_ = problem;
          stop = PortStatus::kInvalidFrame;
          break;
        }
        if (f.IsFd() && !options_.fd) {
          last_error_ = Name() + ": FD frame on a port opened with options.fd = false";
          stop = PortStatus::kUnsupported;
          break;
        }
        ToWire(f, &wire[n]);
        iov[n] = {&wire[n], sizeof(WireFrame)};
        std::memset(&msgs[n], 0, sizeof msgs[n]);
        msgs[n].msg_hdr.msg_iov = &iov[n];
        msgs[n].msg_hdr.msg_iovlen = 1;
      }
      size_t done = 0;
      while (done < n) {
        const int r = sendmmsg(fd_, msgs + done, static_cast<unsigned>(n - done), MSG_NOSIGNAL);
        if (r < 0) {
          if (errno == EINTR) continue;
          last_error_ = Errno(Name() + ": send");
          *sent += done;
          return errno == EPIPE || errno == ECONNRESET ? PortStatus::kClosed : PortStatus::kIoError;
        }
        done += static_cast<size_t>(r);
      }
      *sent += n;
      if (stop != PortStatus::kOk) return stop;
    }
    return PortStatus::kOk;
  }

  PortStatus Receive(Frame* frame, int64_t timeout_us) override {
    size_t got = 0;
    return ReceiveBatch(frame, 1, &got, timeout_us);
  }

  PortStatus ReceiveBatch(Frame* frames, size_t max, size_t* received,
                          int64_t timeout_us) override {
    *received = 0;
    if (max == 0) return PortStatus::kOk;
    const detail::Deadline deadline(timeout_us);
    while (true) {
      const int w = detail::WaitReadable(fd_, deadline.RemainingUs());
      if (w == 0) return PortStatus::kTimeout;
      if (w < 0) {
        last_error_ = Errno(Name() + ": poll");
        return PortStatus::kIoError;
      }
      const PortStatus s = Drain(frames, max, received);
      if (s != PortStatus::kOk || *received > 0) return s;
      if (deadline.RemainingUs() == 0) return PortStatus::kTimeout;
    }
  }

  PortStatus SetFilters(const std::vector<Filter>& filters) override {
    filters_ = filters;
    return PortStatus::kOk;
  }

  std::string Name() const override { return "userspace:" + path_; }
  bool SupportsFd() const override { return options_.fd; }
  bool CanSendErrorFrames() const override { return true; }
  uint64_t DroppedCount() const override { return 0; }

 private:
  // takes the queued packets (up to max accepted frames) without waiting
  PortStatus Drain(Frame* frames, size_t max, size_t* received) {
    while (*received < max) {
      WireFrame wire[kBatch];
      iovec iov[kBatch];
      mmsghdr msgs[kBatch];
      const size_t n = max - *received < kBatch ? max - *received : kBatch;
      for (size_t i = 0; i < n; ++i) {
        iov[i] = {&wire[i], sizeof(WireFrame)};
        std::memset(&msgs[i], 0, sizeof msgs[i]);
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
      }
      const int r = recvmmsg(fd_, msgs, static_cast<unsigned>(n), MSG_DONTWAIT, nullptr);
      if (r < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        last_error_ = Errno(Name() + ": recv");
        return *received > 0 ? PortStatus::kOk : PortStatus::kIoError;
      }
      // an orderly shutdown of the hub reads as a zero-length packet
      if (r >= 1 && msgs[0].msg_len == 0) {
        last_error_ = Name() + ": the bus hub closed the connection";
        return *received > 0 ? PortStatus::kOk : PortStatus::kClosed;
      }
      for (int i = 0; i < r; ++i) {
        if (msgs[i].msg_len == 0) break;
        Frame& out = frames[*received];
        if (!FromWire(wire[i], msgs[i].msg_len, &out)) continue;
        if (!detail::Accepts(options_, filters_, out)) continue;
        ++*received;
      }
      if (static_cast<size_t>(r) < n) break;
    }
    return PortStatus::kOk;
  }

  int fd_;
  std::string path_;
  PortOptions options_;
  std::vector<Filter> filters_;
};

}  // namespace

// ---- the hub ----

UserspaceBusHub::UserspaceBusHub(std::string path, HubOptions options)
    : path_(std::move(path)), options_(std::move(options)) {}

UserspaceBusHub::~UserspaceBusHub() { Stop(); }

bool UserspaceBusHub::Start(std::string* error) {
  if (thread_.joinable()) return true;
  sockaddr_un addr{};
  if (!MakeAddress(path_, &addr, error)) return false;
  // a socket file left by a dead hub is replaced; a live hub is an error
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      *error = "userspace bus: " + path_ + " exists and is not a socket";
      return false;
    }
    const int probe = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    const bool live = connect(probe, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    close(probe);
    if (live) {
      *error = "userspace bus: another hub is listening on " + path_;
      return false;
    }
    unlink(path_.c_str());
  }
  listen_fd_ = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0 || bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      listen(listen_fd_, 64) != 0) {
    *error = Errno("userspace bus: cannot listen on " + path_);
    if (listen_fd_ >= 0) close(listen_fd_);
    listen_fd_ = -1;
    return false;
  }
  wake_fd_ = eventfd(0, EFD_CLOEXEC);
  if (!options_.clock) options_.clock = detail::RealtimeUs;
  thread_ = std::thread([this] { Run(); });
  return true;
}

void UserspaceBusHub::Stop() {
  if (!thread_.joinable()) return;
  const uint64_t one = 1;
  if (write(wake_fd_, &one, sizeof one) < 0) { /* the thread also ends on close */
  }
  thread_.join();
  close(listen_fd_);
  close(wake_fd_);
  listen_fd_ = wake_fd_ = -1;
  unlink(path_.c_str());
}

HubStats UserspaceBusHub::Stats() const {
  return HubStats{frames_.load(), dropped_.load(), members_.load()};
}

void UserspaceBusHub::Run() {
  std::vector<int> members;
  std::FILE* log = options_.log_path.empty() ? nullptr : std::fopen(options_.log_path.c_str(), "a");
  std::vector<pollfd> fds;
  while (true) {
    // wait for the stop signal, a new member or frames
    fds.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    fds.push_back({listen_fd_, POLLIN, 0});
    for (int m : members) fds.push_back({m, POLLIN, 0});
    if (poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if ((fds[0].revents & POLLIN) != 0) break;
    if ((fds[1].revents & POLLIN) != 0) {
      const int m = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (m >= 0) {
        const int bytes = options_.socket_buffer_bytes;
        setsockopt(m, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
        members.push_back(m);
        members_.store(static_cast<int>(members.size()));
      }
    }
    std::vector<int> gone;
    for (size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      const int from = fds[i].fd;
      // relay what this member sent, frame by frame, to every other member
      for (int k = 0; k < 256; ++k) {
        WireFrame w{};
        const ssize_t r = recv(from, &w, sizeof w, MSG_DONTWAIT);
        if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
        if (r <= 0) {
          gone.push_back(from);
          break;
        }
        Frame f;
        if (!FromWire(w, static_cast<size_t>(r), &f) || !ValidateFrame(f).empty()) continue;
        w.t_us = options_.clock();
        f.t_us = w.t_us;
        frames_.fetch_add(1);
        for (int to : members) {
          if (to == from) continue;
          if (send(to, &w, sizeof w, MSG_DONTWAIT | MSG_NOSIGNAL) < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) {
              dropped_.fetch_add(1);
            }
          }
        }
        if (log != nullptr)
          std::fprintf(log, "%s\n", FormatCandumpLine(f, options_.log_interface).c_str());
      }
    }
    for (int g : gone) {
      close(g);
      members.erase(std::remove(members.begin(), members.end(), g), members.end());
    }
    if (!gone.empty()) members_.store(static_cast<int>(members.size()));
  }
  for (int m : members) close(m);
  members_.store(0);
  if (log != nullptr) std::fclose(log);
}

namespace detail {

std::unique_ptr<Port> OpenUserspace(const std::string& path, const PortOptions& options,
                                    std::string* error) {
  sockaddr_un addr{};
  if (!MakeAddress(path, &addr, error)) return nullptr;
  const int fd = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = Errno("userspace:" + path + ": socket");
    return nullptr;
  }
  // the hub may still be starting: retry until the timeout
  const Deadline deadline(options.connect_timeout_ms * 1000LL);
  while (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if ((errno != ENOENT && errno != ECONNREFUSED && errno != EINTR) ||
        deadline.RemainingUs() == 0) {
      *error = Errno("userspace:" + path + ": no bus hub listening (connect)");
      close(fd);
      return nullptr;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::make_unique<UserspacePort>(fd, path, options);
}

}  // namespace detail
}  // namespace halemu::bridge
