// SPDX-License-Identifier: MIT
#include "halemu/bridge/userspace_bus.hpp"

#include <poll.h>
#include <signal.h>
#include <time.h>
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
#include <mutex>
#include <vector>

#include "internal.hpp"

namespace halemu::bridge {
namespace {

// One SOCK_SEQPACKET packet carries one batch: 1..kBatch frames of 88 bytes each, so what a
// sender gives to one SendBatch reaches every receiver at once (never half a batch).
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
constexpr size_t kBatch = 64;                // frames per packet at most
constexpr size_t kPacketMax = kBatch * sizeof(WireFrame);
constexpr char kFdRefusal[] = "FD frame on a port opened with options.fd = false";
// waits at least this long block in the receive call itself (one syscall), us
constexpr int64_t kBlockingReceiveMinUs = 5000;
// a local port blocked on its only member looks at the member list this often, us
constexpr int64_t kLocalSliceUs = 20000;
// with a local port open, the hub's thread looks at the members' sockets this often, ms
constexpr int kSweepMs = 2;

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

bool FromWire(const WireFrame& w, Frame* f) {
  if (w.magic != kWireMagic || w.len > kFdMaxLen) return false;
  *f = Frame{};
  f->id = w.id;
  f->flags = w.flags;
  f->len = w.len;
  f->t_us = w.t_us;
  std::memcpy(f->data, w.data, w.len);
  return true;
}

// Frames in a packet of `bytes` bytes (0: not a packet of whole frames).
size_t PacketFrames(ssize_t bytes) {
  if (bytes <= 0 || static_cast<size_t>(bytes) > kPacketMax ||
      static_cast<size_t>(bytes) % sizeof(WireFrame) != 0) {
    return 0;
  }
  return static_cast<size_t>(bytes) / sizeof(WireFrame);
}

// Up to kPackets queued packets in one recvmmsg (one syscall, not one per packet).
struct PacketReader {
  static constexpr size_t kPackets = 8;
  WireFrame buffers[kPackets][kBatch];
  iovec iov[kPackets];
  mmsghdr msgs[kPackets];

  PacketReader() {
    for (size_t i = 0; i < kPackets; ++i) {
      iov[i] = {buffers[i], sizeof buffers[i]};
      std::memset(&msgs[i], 0, sizeof msgs[i]);
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
  }
  // Reads what is queued on fd without waiting, at most `max_packets`: the number of packets
  // (their sizes in msgs[i].msg_len; a 0 means the peer closed), 0 if none, -1 on error
  // (errno; EAGAIN is 0).
  // Waits for the first packet (the socket's SO_RCVTIMEO bounds the wait), then takes what
  // else is queued: one syscall for wait and read. Packets as Read; 0 on timeout or signal.
  int ReadBlocking(int fd) {
    const int r = recvmmsg(fd, msgs, static_cast<unsigned>(kPackets), MSG_WAITFORONE, nullptr);
    if (r >= 0) return r;
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
    return -1;
  }
  int Read(int fd, size_t max_packets = kPackets) {
    for (;;) {
      const int r = recvmmsg(fd, msgs, static_cast<unsigned>(std::min(max_packets, kPackets)),
                             MSG_DONTWAIT, nullptr);
      if (r >= 0) return r;
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
      return -1;
    }
  }
};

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

  // one packet (one syscall) per kBatch frames
  PortStatus SendBatch(const Frame* frames, size_t count, size_t* sent) override {
    return detail::SendInChunks(*this, frames, count, kBatch, options_.fd, kFdRefusal, &last_error_,
                                sent, [this](const Frame* chunk, size_t n, size_t* done) {
                                  for (size_t i = 0; i < n; ++i) ToWire(chunk[i], &tx_[i]);
                                  while (send(fd_, tx_, n * sizeof(WireFrame), MSG_NOSIGNAL) < 0) {
                                    if (errno == EINTR) continue;
                                    const int err = errno;
                                    last_error_ = Errno(Name() + ": send");
                                    return detail::StatusOfErrno(err);
                                  }
                                  *done = n;
                                  return PortStatus::kOk;
                                });
  }

  PortStatus ReceiveBatch(Frame* frames, size_t max, size_t* received,
                          int64_t timeout_us) override {
    *received = 0;
    if (max == 0) return PortStatus::kOk;
    // the rest of a packet taken earlier comes first, without waiting
    TakePending(frames, max, received);
    if (*received > 0) return Drain(frames, max, received);
    const detail::Deadline deadline(timeout_us);
    // a long wait (the lockstep firmware waiting for its next SYNC) blocks in the receive
    // itself: one syscall instead of poll + receive; SO_RCVTIMEO is kernel ticks coarse, so
    // shorter waits (deadlines inside a period) take the poll path
    while (timeout_us < 0 || deadline.RemainingUs() >= kBlockingReceiveMinUs) {
      const int64_t left = deadline.RemainingUs();
      if (!SetReceiveTimeout(left < 0 ? 0 : left)) break;
      const int r = rx_.ReadBlocking(fd_);
      if (r < 0) {
        last_error_ = Errno(Name() + ": recv");
        return PortStatus::kIoError;
      }
      if (r == 0) {
        if (timeout_us >= 0 && deadline.RemainingUs() == 0) return PortStatus::kTimeout;
        if (errno == EINTR) return PortStatus::kTimeout;  // a signal: the caller looks
        continue;
      }
      const PortStatus st = TakePackets(r, frames, max, received);
      if (st != PortStatus::kOk || *received > 0) return st;
    }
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
  void TakePending(Frame* frames, size_t max, size_t* received) {
    while (*received < max && pending_head_ < pending_count_) {
      frames[(*received)++] = pending_[pending_head_++];
    }
  }

  // the socket's receive timeout, set only when it changes (0 = none)
  bool SetReceiveTimeout(int64_t timeout_us) {
    if (timeout_us == rcvtimeo_us_) return true;
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(timeout_us / 1000000);
    tv.tv_usec = static_cast<suseconds_t>(timeout_us % 1000000);
    if (setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) return false;
    rcvtimeo_us_ = timeout_us;
    return true;
  }

  // takes the queued packets (up to max accepted frames) without waiting, all of them with
  // one syscall; the frames beyond max wait in pending_ for the next call
  PortStatus Drain(Frame* frames, size_t max, size_t* received) {
    if (*received >= max) return PortStatus::kOk;
    const int r = rx_.Read(fd_);
    if (r < 0) {
      last_error_ = Errno(Name() + ": recv");
      return *received > 0 ? PortStatus::kOk : PortStatus::kIoError;
    }
    return TakePackets(r, frames, max, received);
  }

  // the frames of the r packets just read, in order
  PortStatus TakePackets(int r, Frame* frames, size_t max, size_t* received) {
    pending_head_ = pending_count_ = 0;
    for (int k = 0; k < r; ++k) {
      // an orderly shutdown of the hub reads as a zero-length packet
      if (rx_.msgs[k].msg_len == 0) {
        last_error_ = Name() + ": the bus hub closed the connection";
        return *received > 0 ? PortStatus::kOk : PortStatus::kClosed;
      }
      const size_t n = PacketFrames(static_cast<ssize_t>(rx_.msgs[k].msg_len));
      for (size_t i = 0; i < n; ++i) {
        Frame f;
        if (!FromWire(rx_.buffers[k][i], &f)) continue;
        if (!detail::Accepts(options_, filters_, f)) continue;
        if (*received < max) {
          frames[(*received)++] = f;
        } else {
          pending_[pending_count_++] = f;
        }
      }
    }
    return PortStatus::kOk;
  }

  int fd_;
  std::string path_;
  PortOptions options_;
  std::vector<Filter> filters_;
  WireFrame tx_[kBatch];
  PacketReader rx_;
  Frame pending_[PacketReader::kPackets * kBatch];  // accepted frames not yet returned
  size_t pending_head_ = 0, pending_count_ = 0;
  int64_t rcvtimeo_us_ = 0;  // SO_RCVTIMEO now (0: none)
};

}  // namespace

// ---- the hub ----

namespace detail {

/// A fixed-capacity FIFO of frames (allocated once).
class FrameRing {
 public:
  FrameRing() : slots_(4096) {}
  bool Push(const Frame& f) {
    if (count_ == slots_.size()) return false;
    slots_[(head_ + count_) % slots_.size()] = f;
    ++count_;
    return true;
  }
  bool Pop(Frame* f) {
    if (count_ == 0) return false;
    *f = slots_[head_];
    head_ = (head_ + 1) % slots_.size();
    --count_;
    return true;
  }
  size_t size() const { return count_; }
  void clear() { head_ = count_ = 0; }

 private:
  std::vector<Frame> slots_;
  size_t head_ = 0, count_ = 0;
};

/// What the hub's thread and a local port share: the members' sockets, the local port's
/// inbox and the counters. Every relay happens under `mutex`, so there is one bus order.
struct HubCore {
  std::mutex mutex;
  std::vector<int> members;        // hub-side sockets of the socket members
  bool local_attached = false;     // a local port is open (the thread then only accepts)
  FrameRing local_inbox;           // frames for the local port, in bus order
  uint64_t local_dropped = 0;      // inbox overflows
  bool stopped = false;            // Stop() ran: the sockets are closed
  std::FILE* log = nullptr;
  std::string log_interface;
  std::function<uint64_t()> clock;
  int changed_fd = -1;  // eventfd: the member list changed (wakes a local port's wait)
  int local_blocking_fd = -1;  // the member socket a local port blocks on (the sweep skips it)
  int wake_fd = -1;     // eventfd: the hub's thread re-reads its configuration
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> frames{0};
  std::atomic<uint64_t> dropped{0};
  std::atomic<int> member_count{0};
  PacketReader reader;  // receive buffers of ReadAndRelay (under `mutex`)

  ~HubCore() {
    if (changed_fd >= 0) close(changed_fd);
    if (wake_fd >= 0) close(wake_fd);
  }

  void CountMembers() {
    member_count.store(static_cast<int>(members.size()) + (local_attached ? 1 : 0));
  }

  // Stamps the batch wire[0..n) with the hub's clock and sends it as one packet to every
  // socket member but `from` (-1: the local port sent it), and into the local inbox unless
  // the local port sent it. Caller holds `mutex`.
  void Relay(int from, WireFrame* wire, size_t n) {
    if (n == 0) return;
    for (size_t i = 0; i < n; ++i) wire[i].t_us = clock();
    frames.fetch_add(n);
    for (int to : members) {
      if (to == from) continue;
      // a full queue loses the batch for that member (a receive overflow)
      while (send(to, wire, n * sizeof(WireFrame), MSG_DONTWAIT | MSG_NOSIGNAL) < 0) {
        if (errno == EINTR) continue;
        dropped.fetch_add(n);
        break;
      }
    }
    if (local_attached && from != -1) {
      for (size_t i = 0; i < n; ++i) {
        Frame f;
        (void)FromWire(wire[i], &f);
        if (!local_inbox.Push(f)) {
          ++local_dropped;
          dropped.fetch_add(1);
        }
      }
    }
    if (log != nullptr) {
      for (size_t i = 0; i < n; ++i) {
        Frame f;
        (void)FromWire(wire[i], &f);
        std::fprintf(log, "%s\n", FormatCandumpLine(f, log_interface).c_str());
      }
    }
  }

  // Reads the packets socket member `from` has queued (up to 2 x 8, one recvmmsg each) and
  // relays each as it came; false when the member is gone (it is then closed and removed).
  // Caller holds `mutex`.
  bool ReadAndRelay(int from) {
    for (int round = 0; round < 2; ++round) {
      const int r = reader.Read(from);
      if (r < 0) {
        RemoveMember(from);
        return false;
      }
      if (!RelayPackets(from, reader, r)) return false;
      if (static_cast<size_t>(r) < PacketReader::kPackets) return true;
    }
    return true;
  }

  // Relays the r packets `in` holds from member `from`, each as it came; false (member
  // removed) at a zero-length packet, the end of its connection. Caller holds `mutex`.
  bool RelayPackets(int from, PacketReader& in, int r) {
    for (int k = 0; k < r; ++k) {
      if (in.msgs[k].msg_len == 0) {
        RemoveMember(from);
        return false;
      }
      // keep the valid frames of the packet, in order (a malformed packet is dropped)
      WireFrame* wire = in.buffers[k];
      const size_t count = PacketFrames(static_cast<ssize_t>(in.msgs[k].msg_len));
      size_t n = 0;
      for (size_t i = 0; i < count; ++i) {
        Frame f;
        if (!FromWire(wire[i], &f) || !ValidateFrame(f).empty()) continue;
        if (i != n) wire[n] = wire[i];
        ++n;
      }
      Relay(from, wire, n);
    }
    return true;
  }

  void AddMember(int fd) {
    members.push_back(fd);
    CountMembers();
    Signal(changed_fd);
  }

  void RemoveMember(int fd) {
    close(fd);
    members.erase(std::remove(members.begin(), members.end(), fd), members.end());
    CountMembers();
    Signal(changed_fd);
  }

  static void Signal(int event_fd) {
    const uint64_t one = 1;
    if (event_fd >= 0 && write(event_fd, &one, sizeof one) < 0) { /* counter saturated: set */
    }
  }
};

namespace {

// ---- the hub's own member: no socket, relays in the caller's thread ----

class LocalHubPort final : public Port {
 public:
  LocalHubPort(std::shared_ptr<HubCore> core, std::string path, PortOptions options)
      : core_(std::move(core)), path_(std::move(path)), options_(std::move(options)) {}

  ~LocalHubPort() override {
    const std::lock_guard<std::mutex> lock(core_->mutex);
    core_->local_attached = false;
    core_->local_inbox.clear();
    core_->CountMembers();
    // the hub's thread takes the socket members' relaying back
    HubCore::Signal(core_->wake_fd);
  }

  PortStatus SendBatch(const Frame* frames, size_t count, size_t* sent) override {
    return SendInChunks(*this, frames, count, kBatch, options_.fd, kFdRefusal, &last_error_, sent,
                        [this](const Frame* chunk, size_t n, size_t* done) {
                          WireFrame wire[kBatch];
                          for (size_t i = 0; i < n; ++i) ToWire(chunk[i], &wire[i]);
                          const std::lock_guard<std::mutex> lock(core_->mutex);
                          if (core_->stopped) {
                            last_error_ = Name() + ": the bus hub stopped";
                            return PortStatus::kClosed;
                          }
                          core_->Relay(-1, wire, n);
                          *done = n;
                          return PortStatus::kOk;
                        });
  }

  PortStatus ReceiveBatch(Frame* frames, size_t max, size_t* received,
                          int64_t timeout_us) override {
    *received = 0;
    if (max == 0) return PortStatus::kOk;
    const Deadline deadline(timeout_us);
    std::vector<pollfd>& fds = poll_fds_;
    while (true) {
      // what has been relayed to us already
      {
        const std::lock_guard<std::mutex> lock(core_->mutex);
        if (core_->stopped) {
          last_error_ = Name() + ": the bus hub stopped";
          return PortStatus::kClosed;
        }
        Frame f;
        while (*received < max && core_->local_inbox.Pop(&f)) {
          if (Accepts(options_, filters_, f)) frames[(*received)++] = f;
        }
        if (*received > 0) return PortStatus::kOk;
        fds.clear();
        fds.push_back({core_->changed_fd, POLLIN, 0});
        for (int m : core_->members) fds.push_back({m, POLLIN, 0});
        // one socket member (a halemu run: the firmware) and a long wait: block in its
        // receive itself, one syscall instead of ppoll + recvmmsg; the hub's thread leaves
        // that socket alone meanwhile (a member joining is seen within kLocalSliceUs)
        const int64_t left = deadline.RemainingUs();
        if (core_->members.size() == 1 && (left < 0 || left >= kBlockingReceiveMinUs)) {
          core_->local_blocking_fd = core_->members.front();
        }
      }
      if (core_->local_blocking_fd >= 0) {
        const PortStatus st = BlockingReceive(deadline);
        if (st != PortStatus::kOk) return st;
        continue;
      }
      // wait for a member's frames (or a change of members), then relay them
      const int64_t left_us = deadline.RemainingUs();
      timespec ts{};
      if (left_us >= 0) {
        ts.tv_sec = static_cast<time_t>(left_us / 1000000);
        ts.tv_nsec = static_cast<long>(left_us % 1000000) * 1000L;
      }
      const int r = ppoll(fds.data(), fds.size(), left_us < 0 ? nullptr : &ts, nullptr);
      if (r < 0 && errno != EINTR) {
        last_error_ = Errno(Name() + ": poll");
        return PortStatus::kIoError;
      }
      if (r > 0) {
        if ((fds[0].revents & POLLIN) != 0) {
          uint64_t value = 0;
          if (read(core_->changed_fd, &value, sizeof value) < 0) { /* already reset */
          }
        }
        const std::lock_guard<std::mutex> lock(core_->mutex);
        for (size_t i = 1; i < fds.size(); ++i) {
          if (fds[i].revents == 0) continue;
          // still a member (not removed since the list was taken)?
          if (std::find(core_->members.begin(), core_->members.end(), fds[i].fd) ==
              core_->members.end()) {
            continue;
          }
          (void)core_->ReadAndRelay(fds[i].fd);
        }
        continue;
      }
      if (deadline.RemainingUs() == 0) return PortStatus::kTimeout;
    }
  }

  PortStatus SetFilters(const std::vector<Filter>& filters) override {
    filters_ = filters;
    return PortStatus::kOk;
  }

  // Waits in recvmmsg on core_->local_blocking_fd (set under the mutex by the caller) for at
  // most kLocalSliceUs and relays what came in; kOk to look at the inbox again, kTimeout
  // when the deadline passed.
  PortStatus BlockingReceive(const Deadline& deadline) {
    const int fd = core_->local_blocking_fd;
    const int64_t left = deadline.RemainingUs();
    const int64_t slice = left < 0 || left > kLocalSliceUs ? kLocalSliceUs : left;
    int r = 0;
    if (fd != blocking_fd_ || slice != blocking_timeout_us_) {
      timeval tv{};
      tv.tv_sec = static_cast<time_t>(slice / 1000000);
      tv.tv_usec = static_cast<suseconds_t>(slice % 1000000);
      if (setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) == 0) {
        blocking_fd_ = fd;
        blocking_timeout_us_ = slice;
      }
    }
    r = reader_.ReadBlocking(fd);
    const std::lock_guard<std::mutex> lock(core_->mutex);
    core_->local_blocking_fd = -1;
    if (r < 0) {
      core_->RemoveMember(fd);
      return PortStatus::kOk;
    }
    // relay what came in (to the inbox, the log), as ReadAndRelay would have
    if (r > 0 && std::find(core_->members.begin(), core_->members.end(), fd) !=
                     core_->members.end()) {
      if (!core_->RelayPackets(fd, reader_, r)) return PortStatus::kOk;
    }
    if (r == 0 && deadline.RemainingUs() == 0) return PortStatus::kTimeout;
    return PortStatus::kOk;
  }

  std::string Name() const override { return "userspace:" + path_; }
  bool SupportsFd() const override { return options_.fd; }
  bool CanSendErrorFrames() const override { return true; }
  uint64_t DroppedCount() const override {
    const std::lock_guard<std::mutex> lock(core_->mutex);
    return core_->local_dropped;
  }

 private:
  std::shared_ptr<HubCore> core_;
  std::string path_;
  PortOptions options_;
  std::vector<Filter> filters_;
  std::vector<pollfd> poll_fds_;
  PacketReader reader_;              // BlockingReceive's buffers
  int blocking_fd_ = -1;             // the socket whose SO_RCVTIMEO we set
  int64_t blocking_timeout_us_ = 0;  // and its value
};

}  // namespace
}  // namespace detail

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
  core_ = std::make_shared<detail::HubCore>();
  core_->wake_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  core_->changed_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  core_->clock = options_.clock ? options_.clock : detail::RealtimeUs;
  core_->log_interface = options_.log_interface;
  core_->log = options_.log_path.empty() ? nullptr : std::fopen(options_.log_path.c_str(), "a");
  thread_ = std::thread([this] { Run(); });
  return true;
}

void UserspaceBusHub::Stop() {
  if (!thread_.joinable()) return;
  core_->stop.store(true);
  detail::HubCore::Signal(core_->wake_fd);
  thread_.join();
  close(listen_fd_);
  listen_fd_ = -1;
  {
    const std::lock_guard<std::mutex> lock(core_->mutex);
    for (int m : core_->members) close(m);
    core_->members.clear();
    core_->stopped = true;
    core_->member_count.store(0);
    if (core_->log != nullptr) std::fclose(core_->log);
    core_->log = nullptr;
  }
  detail::HubCore::Signal(core_->changed_fd);
  unlink(path_.c_str());
}

HubStats UserspaceBusHub::Stats() const {
  if (!core_) return HubStats{};
  return HubStats{core_->frames.load(), core_->dropped.load(), core_->member_count.load()};
}

std::unique_ptr<Port> UserspaceBusHub::OpenLocalPort(const PortOptions& options,
                                                     std::string* error) {
  if (!core_ || core_->stopped) {
    *error = "userspace bus " + path_ + ": the hub is not running";
    return nullptr;
  }
  const std::lock_guard<std::mutex> lock(core_->mutex);
  if (core_->local_attached) {
    *error = "userspace bus " + path_ + ": a local port is already open";
    return nullptr;
  }
  core_->local_attached = true;
  core_->local_inbox.clear();
  core_->CountMembers();
  // the hub's thread stops polling the members (the local port relays from now on)
  detail::HubCore::Signal(core_->wake_fd);
  return std::make_unique<detail::LocalHubPort>(core_, path_, options);
}

void UserspaceBusHub::Run() {
  detail::HubCore& core = *core_;
  std::vector<pollfd> fds;
  while (!core.stop.load()) {
    // the stop / reconfigure signal, new members, and (without a local port) their frames
    fds.clear();
    fds.push_back({core.wake_fd, POLLIN, 0});
    fds.push_back({listen_fd_, POLLIN, 0});
    bool sweep = false;
    {
      const std::lock_guard<std::mutex> lock(core.mutex);
      if (!core.local_attached) {
        for (int m : core.members) fds.push_back({m, POLLIN, 0});
      }
      // with a local port the members' sockets are swept every kSweepMs only, for frames
      // between two socket members while the local port is not receiving (with one socket
      // member, as in a halemu run, there is nothing to sweep: the local port reads it)
      sweep = core.local_attached && core.members.size() >= 2;
    }
    const int timeout_ms = sweep ? kSweepMs : -1;
    if (poll(fds.data(), fds.size(), timeout_ms) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if ((fds[0].revents & POLLIN) != 0) {
      uint64_t value = 0;
      if (read(core.wake_fd, &value, sizeof value) < 0) { /* already reset */
      }
      continue;
    }
    if ((fds[1].revents & POLLIN) != 0) {
      const int m = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (m >= 0) {
        const int bytes = options_.socket_buffer_bytes;
        setsockopt(m, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
        const std::lock_guard<std::mutex> lock(core.mutex);
        core.AddMember(m);
      }
    }
    // relay what each member sent, batch by batch, to every other member
    const std::lock_guard<std::mutex> lock(core.mutex);
    if (core.local_attached) {
      if (core.members.size() < 2) continue;
      const size_t before = core.local_inbox.size();
      const std::vector<int> members = core.members;
      for (int m : members) {
        if (m != core.local_blocking_fd) (void)core.ReadAndRelay(m);
      }
      // frames for a local port waiting on the sockets we just emptied: wake it
      if (core.local_inbox.size() != before) detail::HubCore::Signal(core.changed_fd);
      continue;
    }
    for (size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      if (std::find(core.members.begin(), core.members.end(), fds[i].fd) == core.members.end()) {
        continue;
      }
      (void)core.ReadAndRelay(fds[i].fd);
    }
  }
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
