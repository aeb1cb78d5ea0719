// SPDX-License-Identifier: MIT
// SocketCAN CAN_RAW port: the only file of halemu that includes <linux/can.h>.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "internal.hpp"

namespace halemu::bridge::detail {
namespace {

// our error classes are SocketCAN's
static_assert(kErrorTxTimeout == CAN_ERR_TX_TIMEOUT && kErrorLostArbitration == CAN_ERR_LOSTARB &&
              kErrorController == CAN_ERR_CRTL && kErrorProtocol == CAN_ERR_PROT &&
              kErrorTransceiver == CAN_ERR_TRX && kErrorNoAck == CAN_ERR_ACK &&
              kErrorBusOff == CAN_ERR_BUSOFF && kErrorBusError == CAN_ERR_BUSERROR &&
              kErrorRestarted == CAN_ERR_RESTARTED && kErrorCounters == CAN_ERR_CNT);
static_assert(kControllerRxWarning == CAN_ERR_CRTL_RX_WARNING &&
              kControllerTxWarning == CAN_ERR_CRTL_TX_WARNING &&
              kControllerRxPassive == CAN_ERR_CRTL_RX_PASSIVE &&
              kControllerTxPassive == CAN_ERR_CRTL_TX_PASSIVE &&
              kControllerActive == CAN_ERR_CRTL_ACTIVE);
static_assert(kFdMaxLen == CANFD_MAX_DLEN && kClassicMaxLen == CAN_MAX_DLEN);

constexpr size_t kBatch = 64;
constexpr size_t kControlBytes = CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t)) + 64;

std::string ErrnoText(const std::string& what, int err) {
  std::string text = what + ": " + std::strerror(err);
  if (err == ENETDOWN) text += " (interface down)";
  return text;
}

std::string Errno(const std::string& what) { return ErrnoText(what, errno); }

void ToKernel(const Frame& f, canfd_frame* k) {
  std::memset(k, 0, sizeof *k);
  if (f.IsError()) {
    k->can_id = CAN_ERR_FLAG | (f.id & CAN_ERR_MASK);
  } else if (f.IsExtended()) {
    k->can_id = CAN_EFF_FLAG | (f.id & CAN_EFF_MASK);
  } else {
    k->can_id = f.id & CAN_SFF_MASK;
  }
  if ((f.flags & kFrameRemote) != 0) k->can_id |= CAN_RTR_FLAG;
  k->len = f.len;
  if (f.IsFd()) {
    k->flags = static_cast<__u8>(CANFD_FDF | ((f.flags & kFrameBrs) != 0 ? CANFD_BRS : 0) |
                                 ((f.flags & kFrameEsi) != 0 ? CANFD_ESI : 0));
  }
  std::memcpy(k->data, f.data, f.len);
}

void FromKernel(const canfd_frame& k, bool fd, Frame* f) {
  *f = Frame{};
  if ((k.can_id & CAN_ERR_FLAG) != 0) {
    f->flags |= kFrameError;
    f->id = k.can_id & CAN_ERR_MASK;
  } else if ((k.can_id & CAN_EFF_FLAG) != 0) {
    f->flags |= kFrameExtended;
    f->id = k.can_id & CAN_EFF_MASK;
  } else {
    f->id = k.can_id & CAN_SFF_MASK;
  }
  if ((k.can_id & CAN_RTR_FLAG) != 0) f->flags |= kFrameRemote;
  if (fd) {
    f->flags |= kFrameFd;
    if ((k.flags & CANFD_BRS) != 0) f->flags |= kFrameBrs;
    if ((k.flags & CANFD_ESI) != 0) f->flags |= kFrameEsi;
  }
  const uint8_t max_len = fd ? kFdMaxLen : kClassicMaxLen;
  f->len = k.len > max_len ? max_len : k.len;
  std::memcpy(f->data, k.data, f->len);
}

class SocketCanPort final : public Port {
 public:
  SocketCanPort(int fd, std::string iface, bool fd_enabled, bool virtual_device,
                PortOptions options)
      : fd_(fd),
        iface_(std::move(iface)),
        fd_enabled_(fd_enabled),
        virtual_(virtual_device),
        options_(std::move(options)) {}
  ~SocketCanPort() override { close(fd_); }

  PortStatus SendBatch(const Frame* frames, size_t count, size_t* sent) override {
    return SendInChunks(
        *this, frames, count, kBatch, fd_enabled_,
        "FD frame on a classic-only socket (MTU or options.fd)", &last_error_, sent,
        [this](const Frame* chunk, size_t n, size_t* done) {
          // to the kernel's layout, one message per frame
          canfd_frame kernel[kBatch];
          iovec iov[kBatch];
          mmsghdr msgs[kBatch];
          for (size_t i = 0; i < n; ++i) {
            ToKernel(chunk[i], &kernel[i]);
            iov[i] = {&kernel[i], chunk[i].IsFd() ? CANFD_MTU : CAN_MTU};
            std::memset(&msgs[i], 0, sizeof msgs[i]);
            msgs[i].msg_hdr.msg_iov = &iov[i];
            msgs[i].msg_hdr.msg_iovlen = 1;
          }
          // sendmmsg may send fewer than asked (queue full): keep going, for a while
          int err = 0;
          const PortStatus st = SendRetrying(
              n, done, static_cast<int64_t>(options_.send_full_timeout_ms) * 1000, &err,
              [&](size_t from) -> long {
                return sendmmsg(fd_, msgs + from, static_cast<unsigned>(n - from), 0);
              },
              [this] { WaitWritable(); });
          if (st == PortStatus::kOk) return st;
          last_error_ = ErrnoText("socketcan:" + iface_ + ": send", err);
          if (err == ENOBUFS || err == EAGAIN) {
            last_error_ += " (the transmit queue stayed full for " +
                           std::to_string(options_.send_full_timeout_ms) +
                           " ms: bus off, or no node acknowledging?)";
          }
          // the kernel refuses error frames on a real interface
          if (err == EINVAL && chunk[*done].IsError()) return PortStatus::kUnsupported;
          return st;
        });
  }

  PortStatus ReceiveBatch(Frame* frames, size_t max, size_t* received,
                          int64_t timeout_us) override {
    *received = 0;
    if (max == 0) return PortStatus::kOk;
    const Deadline deadline(timeout_us);
    while (true) {
      const int w = WaitReadable(fd_, deadline.RemainingUs());
      if (w == 0) return PortStatus::kTimeout;
      if (w < 0) {
        last_error_ = Errno("socketcan:" + iface_ + ": poll");
        return PortStatus::kIoError;
      }
      const PortStatus s = Drain(frames, max, received);
      if (s != PortStatus::kOk || *received > 0) return s;
      if (deadline.RemainingUs() == 0) return PortStatus::kTimeout;
    }
  }

  // takes what is queued, up to max, without waiting
  PortStatus Drain(Frame* frames, size_t max, size_t* received) {
    while (*received < max) {
      const size_t n = max - *received < kBatch ? max - *received : kBatch;
      canfd_frame kernel[kBatch];
      iovec iov[kBatch];
      mmsghdr msgs[kBatch];
      alignas(cmsghdr) char control[kBatch][kControlBytes];
      for (size_t i = 0; i < n; ++i) {
        iov[i] = {&kernel[i], sizeof kernel[i]};
        std::memset(&msgs[i], 0, sizeof msgs[i]);
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
        msgs[i].msg_hdr.msg_control = control[i];
        msgs[i].msg_hdr.msg_controllen = kControlBytes;
      }
      const int r = recvmmsg(fd_, msgs, static_cast<unsigned>(n), MSG_DONTWAIT, nullptr);
      if (r < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        // (the interface going down is reported once, by the first receive after it)
        const int err = errno;
        last_error_ = ErrnoText("socketcan:" + iface_ + ": recv", err);
        return *received > 0 ? PortStatus::kOk : StatusOfErrno(err);
      }
      for (int i = 0; i < r; ++i) {
        const size_t bytes = msgs[i].msg_len;
        if (bytes != CAN_MTU && bytes != CANFD_MTU) continue;  // not a CAN frame
        Frame& out = frames[*received];
        FromKernel(kernel[i], bytes == CANFD_MTU, &out);
        out.t_us = 0;
        // kernel time stamp and receive-overflow counter
        for (cmsghdr* c = CMSG_FIRSTHDR(&msgs[i].msg_hdr); c != nullptr;
             c = CMSG_NXTHDR(&msgs[i].msg_hdr, c)) {
          if (c->cmsg_level != SOL_SOCKET) continue;
          if (c->cmsg_type == SCM_TIMESTAMPNS) {
            timespec ts{};
            std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
            out.t_us = static_cast<uint64_t>(ts.tv_sec) * 1000000ULL +
                       static_cast<uint64_t>(ts.tv_nsec) / 1000U;
          } else if (c->cmsg_type == SO_RXQ_OVFL) {
            uint32_t dropped = 0;
            std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
            dropped_ = dropped;
          }
        }
        if (out.t_us == 0) out.t_us = RealtimeUs();
        ++*received;
      }
      if (static_cast<size_t>(r) < n) break;
    }
    return PortStatus::kOk;
  }

  PortStatus SetFilters(const std::vector<Filter>& filters) override {
    std::vector<can_filter> kernel;
    for (const Filter& f : filters) {
      can_filter k{};
      k.can_id = (f.extended ? CAN_EFF_FLAG : 0U) | (f.id & CAN_EFF_MASK);
      k.can_mask = CAN_EFF_FLAG | (f.mask & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK));
      kernel.push_back(k);
    }
    // no filter list means "everything": one filter with an empty mask
    if (kernel.empty()) kernel.push_back(can_filter{0, 0});
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kernel.data(),
                   static_cast<socklen_t>(kernel.size() * sizeof(can_filter))) != 0) {
      last_error_ = Errno("socketcan:" + iface_ + ": CAN_RAW_FILTER");
      return PortStatus::kIoError;
    }
    return PortStatus::kOk;
  }

  std::string Name() const override { return "socketcan:" + iface_; }
  bool SupportsFd() const override { return fd_enabled_; }
  // a virtual interface (vcan) passes error frames written to it to every socket that asked
  // for them; a hardware driver would not put them on the wire
  bool CanSendErrorFrames() const override { return virtual_; }
  uint64_t DroppedCount() const override { return dropped_; }

 private:
  void WaitWritable() {
    pollfd p{fd_, POLLOUT, 0};
    poll(&p, 1, 10);
  }

  int fd_;
  std::string iface_;
  bool fd_enabled_;
  bool virtual_;
  PortOptions options_;
  uint64_t dropped_ = 0;
};

}  // namespace

std::unique_ptr<Port> OpenSocketCan(const std::string& iface, const PortOptions& options,
                                    std::string* error) {
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    *error = "socketcan: interface name '" + iface + "' must have 1.." +
             std::to_string(IFNAMSIZ - 1) + " characters";
    return nullptr;
  }
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    *error = Errno("socketcan:" + iface + ": socket(PF_CAN) (does the kernel have CAN?)");
    return nullptr;
  }
  const unsigned index = if_nametoindex(iface.c_str());
  if (index == 0) {
    *error = Errno("socketcan:" + iface + ": no such interface");
    close(fd);
    return nullptr;
  }
  // FD only where the interface's MTU carries it
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
  const bool fd_capable = ioctl(fd, SIOCGIFMTU, &ifr) == 0 && ifr.ifr_mtu == CANFD_MTU;
  bool fd_enabled = false;
  const int on = 1;
  if (options.fd && fd_capable &&
      setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) == 0) {
    fd_enabled = true;
  }
  const can_err_mask_t err_mask = options.receive_errors ? CAN_ERR_MASK : 0U;
  setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
  setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
  // room for bursts while the owner is busy (the force variant lifts rmem_max for root)
  const int rcvbuf = options.receive_buffer_bytes;
  if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) != 0) {
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    *error = Errno("socketcan:" + iface + ": bind");
    close(fd);
    return nullptr;
  }
  // hardware interfaces have a device link in sysfs; vcan has none
  const bool virtual_device = access(("/sys/class/net/" + iface + "/device").c_str(), F_OK) != 0;
  return std::make_unique<SocketCanPort>(fd, iface, fd_enabled, virtual_device, options);
}

}  // namespace halemu::bridge::detail
