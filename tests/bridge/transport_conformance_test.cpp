// SPDX-License-Identifier: MIT
// One conformance suite for every transport (loopback, userspace bus, shared memory,
// SocketCAN). The
// SocketCAN instance runs when HALEMU_SOCKETCAN is set (the bridge.transport_socketcan test
// sets it and runs this binary through tools/with-vcan); with HALEMU_SOCKETCAN=require a
// missing vcan0 is a failure, not a skip.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "halemu/bridge/port.hpp"
#include "halemu/bridge/shm_bus.hpp"
#include "halemu/bridge/userspace_bus.hpp"

namespace halemu::bridge {
namespace {

constexpr int64_t kWaitUs = 5000000;  // generous: UML syscalls are ~20x slower

Frame Data(uint32_t id, std::vector<uint8_t> bytes, uint8_t flags = 0) {
  Frame f;
  f.id = id;
  f.flags = flags;
  f.len = static_cast<uint8_t>(bytes.size());
  if (!bytes.empty()) std::memcpy(f.data, bytes.data(), bytes.size());
  return f;
}

// Same frame on the wire (time stamps aside).
void ExpectSameFrame(const Frame& got, const Frame& want) {
  EXPECT_EQ(got.id, want.id);
  EXPECT_EQ(got.flags, want.flags);
  ASSERT_EQ(got.len, want.len);
  EXPECT_EQ(std::memcmp(got.data, want.data, want.len), 0);
}

std::string TempDir() {
  char tmpl[] = "/tmp/halemu-transport-XXXXXX";
  const char* dir = mkdtemp(tmpl);
  return dir != nullptr ? dir : "/tmp";
}

class TransportConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const std::string kind = GetParam();
    if (kind == "loopback") {
      static int counter = 0;
      spec_ = "loopback:conformance" + std::to_string(++counter);
    } else if (kind == "userspace" || kind == "userspace_local") {
      // userspace_local: the first member is the hub's own local port (the emulator's)
      local_ = kind == "userspace_local";
      dir_ = TempDir();
      hub_ = std::make_unique<UserspaceBusHub>(dir_ + "/bus.sock");
      std::string error;
      ASSERT_TRUE(hub_->Start(&error)) << error;
      spec_ = "userspace:" + hub_->path();
    } else if (kind == "shm") {
      std::string error;
      shm_ = ShmBus::Create("conformance", &error);
      ASSERT_NE(shm_, nullptr) << error;
      spec_ = shm_->Interface();
    } else {
      const char* mode = std::getenv("HALEMU_SOCKETCAN");
      if (mode == nullptr) {
        GTEST_SKIP() << "SocketCAN instance runs in ctest bridge.transport_socketcan "
                        "(HALEMU_SOCKETCAN set, through tools/with-vcan)";
      }
      if (!SocketCanInterfaceExists("vcan0")) {
        if (std::strcmp(mode, "require") == 0) {
          FAIL() << "HALEMU_SOCKETCAN=require but there is no SocketCAN interface vcan0";
        }
        GTEST_SKIP() << "no vcan0";
      }
      spec_ = "socketcan:vcan0";
    }
  }

  void TearDown() override {
    ports_.clear();
    shm_.reset();
    if (hub_) hub_->Stop();
    if (!dir_.empty()) rmdir(dir_.c_str());
  }

  // a new member of the bus
  Port* Open(PortOptions options = {}) {
    OpenResult r;
    if (local_ && ports_.empty()) {
      r.port = hub_->OpenLocalPort(options, &r.error);
    } else {
      r = OpenPort(spec_, options);
    }
    EXPECT_NE(r.port, nullptr) << r.error;
    if (!r.port) return nullptr;
    ports_.push_back(std::move(r.port));
    // the userspace hub relays to members it has accepted: wait until it has all of them
    if (hub_) {
      for (int i = 0; i < 500 && hub_->Stats().members < static_cast<int>(ports_.size()); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    return ports_.back().get();
  }

  std::string spec_;
  bool local_ = false;
  std::string dir_;
  std::unique_ptr<UserspaceBusHub> hub_;
  std::unique_ptr<ShmBus> shm_;
  std::vector<std::unique_ptr<Port>> ports_;
};

TEST_P(TransportConformance, AFrameReachesEveryOtherMemberButNotItsSender) {
  Port* a = Open();
  Port* b = Open();
  Port* c = Open();
  ASSERT_TRUE(a && b && c);
  const Frame sent = Data(0x123, {0xDE, 0xAD, 0xBE, 0xEF});
  ASSERT_EQ(a->Send(sent), PortStatus::kOk) << a->LastError();
  Frame got;
  ASSERT_EQ(b->Receive(&got, kWaitUs), PortStatus::kOk);
  ExpectSameFrame(got, sent);
  ASSERT_EQ(c->Receive(&got, kWaitUs), PortStatus::kOk);
  ExpectSameFrame(got, sent);
  // the sender does not hear itself: the next thing it hears is b's reply
  ASSERT_EQ(b->Send(Data(0x124, {1})), PortStatus::kOk);
  ASSERT_EQ(a->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_EQ(got.id, 0x124U);
}

TEST_P(TransportConformance, CarriesFdExtendedAndRemoteFrames) {
  Port* a = Open();
  Port* b = Open();
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->SupportsFd());
  std::vector<uint8_t> payload(64);
  for (size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<uint8_t>(i * 7 + 1);
  const Frame fd = Data(0x7FF, payload, kFrameFd | kFrameBrs);
  const Frame ext = Data(0x1ABCDEF0, {0, 1, 2}, kFrameExtended);
  Frame remote = Data(0x321, {}, kFrameRemote);
  remote.len = 4;
  const Frame fd12 = Data(0x010, std::vector<uint8_t>(12, 0xA5), kFrameFd | kFrameEsi);
  for (const Frame& f : {fd, ext, remote, fd12}) ASSERT_EQ(a->Send(f), PortStatus::kOk);
  for (const Frame& want : {fd, ext, fd12}) {
    Frame got;
    ASSERT_EQ(b->Receive(&got, kWaitUs), PortStatus::kOk);
    if (got.id == remote.id) {
      EXPECT_EQ(got.flags, kFrameRemote);
      EXPECT_EQ(got.len, 4);
      ASSERT_EQ(b->Receive(&got, kWaitUs), PortStatus::kOk);
    }
    ExpectSameFrame(got, want);
  }
}

TEST_P(TransportConformance, ClassicOnlyPortsNeitherSendNorSeeFdFrames) {
  Port* fd_port = Open();
  PortOptions classic;
  classic.fd = false;
  Port* classic_port = Open(classic);
  ASSERT_TRUE(fd_port && classic_port);
  EXPECT_FALSE(classic_port->SupportsFd());
  EXPECT_EQ(classic_port->Send(Data(0x100, {1, 2}, kFrameFd)), PortStatus::kUnsupported);
  ASSERT_EQ(fd_port->Send(Data(0x101, {1, 2}, kFrameFd)), PortStatus::kOk);
  ASSERT_EQ(fd_port->Send(Data(0x102, {3})), PortStatus::kOk);
  Frame got;
  ASSERT_EQ(classic_port->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_EQ(got.id, 0x102U);  // the FD frame was not delivered
}

TEST_P(TransportConformance, FiltersPassOnlyMatchingIdentifiers) {
  Port* a = Open();
  Port* b = Open();
  ASSERT_TRUE(a && b);
  // 0x100..0x10F standard, and one exact extended identifier
  ASSERT_EQ(b->SetFilters({Filter{0x100, 0x7F0, false}, Filter{0x18DAF110, 0x1FFFFFFF, true}}),
            PortStatus::kOk);
  const std::vector<Frame> frames = {Data(0x205, {1}),
                                     Data(0x105, {2}),
                                     Data(0x100, {3}, kFrameExtended),
                                     Data(0x18DAF110, {4}, kFrameExtended),
                                     Data(0x10F, {5}),
                                     Data(0x7FF, {6})};
  for (const Frame& f : frames) ASSERT_EQ(a->Send(f), PortStatus::kOk);
  ASSERT_EQ(a->Send(Data(0x10A, {7})), PortStatus::kOk);  // end marker
  std::vector<uint8_t> seen;
  Frame got;
  while (seen.empty() || seen.back() != 7) {
    ASSERT_EQ(b->Receive(&got, kWaitUs), PortStatus::kOk);
    seen.push_back(got.data[0]);
  }
  EXPECT_EQ(seen, (std::vector<uint8_t>{2, 4, 5, 7}));
  // clearing the filters lets everything through again
  ASSERT_EQ(b->SetFilters({}), PortStatus::kOk);
  ASSERT_EQ(a->Send(Data(0x7FF, {8})), PortStatus::kOk);
  ASSERT_EQ(b->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_EQ(got.data[0], 8);
}

TEST_P(TransportConformance, EveryReceiverSeesOneBusOrderAndEachSendersOwnOrder) {
  // as on a CAN bus: frames of different senders may interleave in any order (arbitration,
  // queueing), but every receiver sees the same sequence, and each sender's frames in its
  // own sending order
  Port* a = Open();
  Port* b = Open();
  Port* c = Open();
  Port* d = Open();
  ASSERT_TRUE(a && b && c && d);
  constexpr int kFrames = 300;
  for (int k = 0; k < kFrames; ++k) {
    Port* from = k % 3 == 0 ? b : a;
    ASSERT_EQ(from->Send(Data(0x200 + static_cast<uint32_t>(k % 2),
                              {static_cast<uint8_t>(k), static_cast<uint8_t>(k >> 8)})),
              PortStatus::kOk);
  }
  std::vector<std::vector<int>> seen(2);
  for (int i = 0; i < 2; ++i) {
    Port* listener = i == 0 ? c : d;
    for (int k = 0; k < kFrames; ++k) {
      Frame got;
      ASSERT_EQ(listener->Receive(&got, kWaitUs), PortStatus::kOk) << "frame " << k;
      seen[i].push_back(got.data[0] | (got.data[1] << 8));
    }
  }
  EXPECT_EQ(seen[0], seen[1]);
  int last_a = -1;
  int last_b = -1;
  for (int k : seen[0]) {
    int& last = k % 3 == 0 ? last_b : last_a;
    EXPECT_GT(k, last) << "a sender's frames out of order";
    last = k;
  }
}

TEST_P(TransportConformance, BatchesKeepOrderAndCount) {
  Port* a = Open();
  Port* b = Open();
  ASSERT_TRUE(a && b);
  std::vector<Frame> out;
  for (int k = 0; k < 150; ++k) {
    out.push_back(Data(0x300, {static_cast<uint8_t>(k)}, k % 2 ? kFrameFd | kFrameBrs : 0));
  }
  size_t sent = 0;
  ASSERT_EQ(a->SendBatch(out.data(), out.size(), &sent), PortStatus::kOk) << a->LastError();
  EXPECT_EQ(sent, out.size());
  std::vector<Frame> in;
  Frame buffer[40];
  while (in.size() < out.size()) {
    size_t got = 0;
    ASSERT_EQ(b->ReceiveBatch(buffer, 40, &got, kWaitUs), PortStatus::kOk);
    ASSERT_GE(got, 1U);
    ASSERT_LE(got, 40U);
    in.insert(in.end(), buffer, buffer + got);
  }
  ASSERT_EQ(in.size(), out.size());
  for (size_t k = 0; k < out.size(); ++k) ExpectSameFrame(in[k], out[k]);
  // a batch stops at an invalid frame: the ones before it are sent
  out[3].len = 9;  // classic frame with 9 bytes
  EXPECT_EQ(a->SendBatch(out.data(), 5, &sent), PortStatus::kInvalidFrame);
  EXPECT_EQ(sent, 3U);
}

TEST_P(TransportConformance, ReceiveTimesOutOnAQuietBus) {
  Port* a = Open();
  Port* b = Open();
  ASSERT_TRUE(a && b);
  Frame got;
  EXPECT_EQ(b->Receive(&got, 0), PortStatus::kTimeout);
  EXPECT_EQ(b->Receive(&got, 20000), PortStatus::kTimeout);
  size_t n = 7;
  EXPECT_EQ(b->ReceiveBatch(&got, 1, &n, 1000), PortStatus::kTimeout);
  EXPECT_EQ(n, 0U);
}

TEST_P(TransportConformance, InvalidFramesAreRefusedAndNeverReachTheBus) {
  Port* a = Open();
  Port* b = Open();
  ASSERT_TRUE(a && b);
  Frame too_long = Data(0x100, std::vector<uint8_t>(9, 0));
  EXPECT_EQ(a->Send(too_long), PortStatus::kInvalidFrame);
  EXPECT_NE(a->LastError().find("frame.len"), std::string::npos) << a->LastError();
  EXPECT_EQ(a->Send(Data(0x800, {1})), PortStatus::kInvalidFrame);  // 12-bit id, no EFF
  Frame fd13 = Data(0x100, std::vector<uint8_t>(13, 0), kFrameFd);
  EXPECT_EQ(a->Send(fd13), PortStatus::kInvalidFrame);
  EXPECT_EQ(a->Send(Data(0x100, {1}, kFrameBrs)), PortStatus::kInvalidFrame);  // BRS, not FD
  ASSERT_EQ(a->Send(Data(0x101, {0x55})), PortStatus::kOk);
  Frame got;
  ASSERT_EQ(b->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_EQ(got.id, 0x101U);  // the first thing on the bus is the valid frame
}

TEST_P(TransportConformance, ReceivedFramesCarryWallClockTimeStampsInOrder) {
  Port* a = Open();
  Port* b = Open();
  ASSERT_TRUE(a && b);
  const auto wall_us = [] {
    return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  };
  const uint64_t before = wall_us();
  for (int k = 0; k < 20; ++k)
    ASSERT_EQ(a->Send(Data(0x400, {static_cast<uint8_t>(k)})), PortStatus::kOk);
  uint64_t last = 0;
  for (int k = 0; k < 20; ++k) {
    Frame got;
    ASSERT_EQ(b->Receive(&got, kWaitUs), PortStatus::kOk);
    EXPECT_GE(got.t_us + 1000, before);  // same clock (a kernel stamp may lead by a hair)
    EXPECT_LE(got.t_us, wall_us() + 1000);
    EXPECT_GE(got.t_us, last);
    last = got.t_us;
  }
}

TEST_P(TransportConformance, ErrorFramesReachOnlyPortsThatAskForThem) {
  Port* a = Open();
  Port* wants = Open();
  PortOptions no_errors;
  no_errors.receive_errors = false;
  Port* ignores = Open(no_errors);
  ASSERT_TRUE(a && wants && ignores);
  if (!a->CanSendErrorFrames()) {
    GTEST_SKIP() << a->Name() << " cannot inject error frames (the kernel reports real ones)";
  }
  Frame err;
  err.flags = kFrameError;
  err.id = kErrorBusOff | kErrorCounters;
  err.len = 8;
  err.data[6] = 255;  // TX error counter
  ASSERT_EQ(a->Send(err), PortStatus::kOk) << a->LastError();
  ASSERT_EQ(a->Send(Data(0x555, {1})), PortStatus::kOk);
  Frame got;
  ASSERT_EQ(wants->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_TRUE(got.IsError());
  EXPECT_EQ(got.id, kErrorBusOff | kErrorCounters);
  EXPECT_EQ(got.data[6], 255);
  ASSERT_EQ(ignores->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_FALSE(got.IsError());
  EXPECT_EQ(got.id, 0x555U);
}

INSTANTIATE_TEST_SUITE_P(Transports, TransportConformance,
                         ::testing::Values("loopback", "userspace", "userspace_local", "shm",
                                           "socketcan"),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           return param.param;
                         });

// ---- choosing a transport ----

TEST(OpenPort, AutoFallsBackToTheUserspaceBusAndSaysWhy) {
  const std::string dir = TempDir();
  UserspaceBusHub hub(dir + "/bus.sock");
  std::string error;
  ASSERT_TRUE(hub.Start(&error)) << error;
  PortOptions options;
  options.userspace_path = hub.path();
  const OpenResult r = OpenPort("auto:nosuchcan7", options);
  ASSERT_NE(r.port, nullptr) << r.error;
  EXPECT_EQ(r.port->Name(), "userspace:" + hub.path());
  EXPECT_NE(r.description.find("no SocketCAN interface 'nosuchcan7'"), std::string::npos)
      << r.description;
  EXPECT_NE(r.description.find("userspace:" + hub.path()), std::string::npos);
  hub.Stop();
  rmdir(dir.c_str());
}

TEST(OpenPort, AutoPicksSocketCanWhenTheInterfaceExists) {
  if (std::getenv("HALEMU_SOCKETCAN") == nullptr || !SocketCanInterfaceExists("vcan0")) {
    GTEST_SKIP() << "needs vcan0 (runs in bridge.transport_socketcan)";
  }
  PortOptions options;
  options.userspace_path = "/nonexistent/bus.sock";
  const OpenResult r = OpenPort("auto", options);
  ASSERT_NE(r.port, nullptr) << r.error;
  EXPECT_EQ(r.port->Name(), "socketcan:vcan0");
  EXPECT_NE(r.description.find("vcan0 exists"), std::string::npos) << r.description;
}

TEST(OpenPort, BadInterfaceStringsNameTheProblem) {
  OpenResult r = OpenPort("socketcan:nosuchcan7");
  EXPECT_EQ(r.port, nullptr);
  EXPECT_NE(r.error.find("nosuchcan7"), std::string::npos) << r.error;
  PortOptions quick;
  quick.connect_timeout_ms = 50;
  r = OpenPort("userspace:/nonexistent/dir/bus.sock", quick);
  EXPECT_EQ(r.port, nullptr);
  EXPECT_NE(r.error.find("/nonexistent/dir/bus.sock"), std::string::npos) << r.error;
  r = OpenPort("flexray:bus0");
  EXPECT_EQ(r.port, nullptr);
  EXPECT_NE(r.error.find("socketcan:IFACE"), std::string::npos) << r.error;
  r = OpenPort("userspace");
  EXPECT_EQ(r.port, nullptr);
  EXPECT_NE(r.error.find("socket path"), std::string::npos) << r.error;
}

PortOptions QuickOptions() {
  PortOptions options;
  options.connect_timeout_ms = 50;
  return options;
}

TEST(UserspaceBusHub, RefusesASecondLiveHubAndReplacesAStaleSocket) {
  const std::string dir = TempDir();
  const std::string path = dir + "/bus.sock";
  std::string error;
  {
    UserspaceBusHub first(path);
    ASSERT_TRUE(first.Start(&error)) << error;
    UserspaceBusHub second(path);
    EXPECT_FALSE(second.Start(&error));
    EXPECT_NE(error.find("another hub"), std::string::npos) << error;
  }
  // a stale socket file (a hub that died without cleaning up): nobody answers, it is replaced
  const int stale = socket(AF_UNIX, SOCK_SEQPACKET, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(bind(stale, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  close(stale);
  EXPECT_EQ(OpenPort("userspace:" + path, QuickOptions()).port, nullptr);
  UserspaceBusHub third(path);
  EXPECT_TRUE(third.Start(&error)) << error;
  third.Stop();
  rmdir(dir.c_str());
}

TEST(UserspaceBusHub, AMemberThatDoesNotReadLosesFramesWithoutStallingTheBus) {
  // like a CAN controller's full receive buffer: the silent member's frames are dropped and
  // counted; the sender never blocks and a member that reads gets every frame in order
  const std::string dir = TempDir();
  HubOptions options;
  options.socket_buffer_bytes = 32 * 1024;  // a few dozen frames per member
  UserspaceBusHub hub(dir + "/bus.sock", options);
  std::string error;
  ASSERT_TRUE(hub.Start(&error)) << error;
  OpenResult sender = OpenPort("userspace:" + hub.path());
  OpenResult reader = OpenPort("userspace:" + hub.path());
  OpenResult silent = OpenPort("userspace:" + hub.path());
  ASSERT_TRUE(sender.port && reader.port && silent.port);
  for (int i = 0; i < 500 && hub.Stats().members < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  constexpr int kBursts = 20;
  constexpr int kBurst = 25;
  for (int burst = 0; burst < kBursts; ++burst) {
    for (int i = 0; i < kBurst; ++i) {
      const int k = burst * kBurst + i;
      ASSERT_EQ(
          sender.port->Send(Data(0x100, {static_cast<uint8_t>(k), static_cast<uint8_t>(k >> 8)})),
          PortStatus::kOk);
    }
    for (int i = 0; i < kBurst; ++i) {
      Frame got;
      ASSERT_EQ(reader.port->Receive(&got, kWaitUs), PortStatus::kOk);
      ASSERT_EQ(got.data[0] | (got.data[1] << 8), burst * kBurst + i);
    }
  }
  EXPECT_EQ(hub.Stats().frames, static_cast<uint64_t>(kBursts * kBurst));
  EXPECT_GT(hub.Stats().dropped, static_cast<uint64_t>(kBursts * kBurst / 2));
  // what the silent member has queued is the oldest frames, in order
  Frame got;
  ASSERT_EQ(silent.port->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_EQ(got.data[0], 0);
  hub.Stop();
  rmdir(dir.c_str());
}

TEST(UserspaceBusHub, WritesEveryRelayedFrameToItsCandumpLog) {
  const std::string dir = TempDir();
  HubOptions options;
  options.log_path = dir + "/bus.log";
  options.clock = [] { return uint64_t{1700000000123456}; };
  UserspaceBusHub hub(dir + "/bus.sock", options);
  std::string error;
  ASSERT_TRUE(hub.Start(&error)) << error;
  OpenResult a = OpenPort("userspace:" + hub.path());
  OpenResult b = OpenPort("userspace:" + hub.path());
  ASSERT_TRUE(a.port && b.port);
  ASSERT_EQ(a.port->Send(Data(0x123, {0xDE, 0xAD}, kFrameFd | kFrameBrs)), PortStatus::kOk);
  Frame got;
  ASSERT_EQ(b.port->Receive(&got, kWaitUs), PortStatus::kOk);
  EXPECT_EQ(got.t_us, 1700000000123456U);  // the hub's clock stamps the frame
  hub.Stop();
  std::ifstream log(options.log_path);
  std::string line;
  ASSERT_TRUE(std::getline(log, line));
  EXPECT_EQ(line, "(1700000000.123456) userspace 123##1DEAD");
  unlink(options.log_path.c_str());
  rmdir(dir.c_str());
}

// ---- the shared-memory bus across processes ----

// A child process opening `iface` and echoing every frame back with id + 1 until it reads
// id 0x7FF; its exit code says how its receive ended (0 closed, 1 open failed, 2 timeout).
pid_t StartEchoChild(const std::string& iface) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  OpenResult r = OpenPort(iface);
  if (!r.port) _exit(1);
  for (;;) {
    Frame f;
    const PortStatus st = r.port->Receive(&f, 10000000);
    if (st == PortStatus::kClosed) _exit(0);
    if (st != PortStatus::kOk) _exit(2);
    if (f.id == 0x7FF) _exit(3);
    f.id += 1;
    (void)r.port->Send(f);
  }
}

int WaitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(ShmBus, AnotherProcessAnswersEveryFrameInOrder) {
  std::string error;
  auto bus = ShmBus::Create("echo", &error);
  ASSERT_NE(bus, nullptr) << error;
  OpenResult mine = OpenPort(bus->Interface());
  ASSERT_NE(mine.port, nullptr) << mine.error;
  const pid_t child = StartEchoChild(bus->Interface());
  // until the child has joined, frames reach nobody: ping until it answers
  Frame got;
  bool joined = false;
  for (int i = 0; i < 500 && !joined; ++i) {
    ASSERT_EQ(mine.port->Send(Data(0x010, {0})), PortStatus::kOk);
    joined = mine.port->Receive(&got, 10000) == PortStatus::kOk;
  }
  ASSERT_TRUE(joined);
  while (mine.port->Receive(&got, 20000) == PortStatus::kOk) {
  }
  // a lockstep exchange: a batch out, the answers back, 1000 times
  for (int k = 0; k < 1000; ++k) {
    std::vector<Frame> batch;
    for (uint32_t i = 0; i < 10; ++i) batch.push_back(Data(0x100 + 2 * i, {uint8_t(k), uint8_t(i)}));
    size_t sent = 0;
    ASSERT_EQ(mine.port->SendBatch(batch.data(), batch.size(), &sent), PortStatus::kOk);
    for (uint32_t i = 0; i < 10; ++i) {
      ASSERT_EQ(mine.port->Receive(&got, kWaitUs), PortStatus::kOk) << "period " << k;
      EXPECT_EQ(got.id, 0x101 + 2 * i);
      EXPECT_EQ(got.data[0], uint8_t(k));
      EXPECT_EQ(got.data[1], uint8_t(i));
    }
  }
  EXPECT_EQ(mine.port->DroppedCount(), 0u);
  ASSERT_EQ(mine.port->Send(Data(0x7FF, {})), PortStatus::kOk);
  EXPECT_EQ(WaitExit(child), 3);
}

TEST(ShmBus, AMemberSeesTheBusClosedWhenItsCreatorEndsInsteadOfWaitingForever) {
  // the creator is a child process that is killed; we are the other member
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t creator = fork();
  if (creator == 0) {
    std::string error;
    auto bus = ShmBus::Create("creator", &error);
    if (!bus) _exit(1);
    const std::string iface = bus->Interface() + "\n";
    if (write(pipe_fds[1], iface.data(), iface.size()) < 0) _exit(1);
    for (;;) pause();
  }
  char buf[256] = {};
  ASSERT_GT(read(pipe_fds[0], buf, sizeof buf - 1), 0);
  std::string iface(buf);
  iface.pop_back();
  OpenResult r = OpenPort(iface);
  ASSERT_NE(r.port, nullptr) << r.error;
  Frame got;
  EXPECT_EQ(r.port->Receive(&got, 30000), PortStatus::kTimeout);
  ASSERT_EQ(kill(creator, SIGKILL), 0);
  EXPECT_EQ(WaitExit(creator), 128 + SIGKILL);
  // a receive that would wait 10 s ends within the liveness check (20 ms), closed
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(r.port->Receive(&got, 10000000), PortStatus::kClosed);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  close(pipe_fds[0]);
  close(pipe_fds[1]);
}

TEST(ShmBus, ClosingTheBusWakesAndClosesASleepingMemberAtOnce) {
  std::string error;
  auto bus = ShmBus::Create("closing", &error);
  ASSERT_NE(bus, nullptr) << error;
  const pid_t child = StartEchoChild(bus->Interface());
  OpenResult mine = OpenPort(bus->Interface());
  ASSERT_NE(mine.port, nullptr) << mine.error;
  Frame got;
  bool joined = false;
  for (int i = 0; i < 500 && !joined; ++i) {
    ASSERT_EQ(mine.port->Send(Data(0x010, {0})), PortStatus::kOk);
    joined = mine.port->Receive(&got, 10000) == PortStatus::kOk;
  }
  ASSERT_TRUE(joined);
  mine.port.reset();
  bus.reset();
  EXPECT_EQ(WaitExit(child), 0);  // its 10 s receive ended closed
}

TEST(ShmBus, AMemberThatDoesNotReadLosesFramesCountedWithoutStallingTheSender) {
  std::string error;
  auto bus = ShmBus::Create("overflow", &error);
  ASSERT_NE(bus, nullptr) << error;
  OpenResult a = OpenPort(bus->Interface());
  OpenResult slow = OpenPort(bus->Interface());
  ASSERT_TRUE(a.port && slow.port);
  const int extra = 100;
  for (int k = 0; k < kShmRingFrames + extra; ++k) {
    ASSERT_EQ(a.port->Send(Data(0x200, {uint8_t(k)})), PortStatus::kOk);
  }
  EXPECT_EQ(slow.port->DroppedCount(), static_cast<uint64_t>(extra));
  // what it has is the first kShmRingFrames frames, in order
  Frame got;
  for (int k = 0; k < kShmRingFrames; ++k) {
    ASSERT_EQ(slow.port->Receive(&got, 0), PortStatus::kOk);
    EXPECT_EQ(got.data[0], uint8_t(k));
  }
  EXPECT_EQ(slow.port->Receive(&got, 0), PortStatus::kTimeout);
}

TEST(ShmBus, AFileThatIsNotABusIsRefused) {
  const std::string dir = TempDir();
  const std::string path = dir + "/not-a-bus";
  std::ofstream(path) << std::string(1 << 20, 'x');
  OpenResult r = OpenPort("shm:" + path);
  EXPECT_EQ(r.port, nullptr);
  EXPECT_NE(r.error.find("not a halemu shared-memory bus"), std::string::npos) << r.error;
  OpenResult none = OpenPort("shm:" + dir + "/missing");
  EXPECT_EQ(none.port, nullptr);
  EXPECT_NE(none.error.find("No such file"), std::string::npos) << none.error;
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

// ---- SocketCAN against can-utils (an outside tool sees our traffic and we see its) ----

TEST(SocketCanInterop, CanUtilsAndOurPortsSeeEachOthersFrames) {
  if (std::getenv("HALEMU_SOCKETCAN") == nullptr || !SocketCanInterfaceExists("vcan0")) {
    GTEST_SKIP() << "needs vcan0 (runs in bridge.transport_socketcan)";
  }
  OpenResult r = OpenPort("socketcan:vcan0");
  ASSERT_NE(r.port, nullptr) << r.error;
  Port& port = *r.port;
  // cansend -> our port
  ASSERT_EQ(std::system("cansend vcan0 1AB##30011223344556677"), 0);
  Frame got;
  ASSERT_EQ(port.Receive(&got, kWaitUs), PortStatus::kOk);
  Frame want;
  std::string error;
  ASSERT_TRUE(ParseCandump("1AB##30011223344556677", &want, &error)) << error;
  ExpectSameFrame(got, want);
  // our port -> candump -L: send numbered frames until candump has logged three of them
  const std::string log = "/tmp/halemu-candump-" + std::to_string(getpid()) + ".log";
  const pid_t child = fork();
  if (child == 0) {
    const std::string cmd = "exec candump -L -n 3 vcan0 > " + log;
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(child, 0);
  std::vector<Frame> sent;
  int status = 0;
  for (int k = 0; k < 1000 && waitpid(child, &status, WNOHANG) == 0; ++k) {
    sent.push_back(Data(0x2C0, {static_cast<uint8_t>(k), static_cast<uint8_t>(k >> 8), 0xEE},
                        kFrameFd | kFrameBrs));
    ASSERT_EQ(port.Send(sent.back()), PortStatus::kOk);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (waitpid(child, &status, WNOHANG) == 0) {
    kill(child, SIGKILL);
    waitpid(child, &status, 0);
    FAIL() << "candump logged fewer than three frames";
  }
  std::ifstream in(log);
  std::string line;
  std::vector<Frame> logged;
  while (std::getline(in, line)) {
    Frame f;
    ASSERT_TRUE(ParseCandump(line, &f, &error)) << error << ": " << line;
    logged.push_back(f);
  }
  unlink(log.c_str());
  ASSERT_EQ(logged.size(), 3U);
  // three consecutive frames of ours, byte for byte
  const int first = logged[0].data[0] | (logged[0].data[1] << 8);
  for (int i = 0; i < 3; ++i) ExpectSameFrame(logged[i], sent.at(static_cast<size_t>(first + i)));
}

// ---- SocketCAN: the interface goes down and comes back (root: user-mode Linux) ----

TEST(SocketCanInterop, AnInterfaceDownIsClosedOnReceiveAndSendAndThePortsWorkAgainWhenUp) {
  if (std::getenv("HALEMU_SOCKETCAN") == nullptr || !SocketCanInterfaceExists("vcan0")) {
    GTEST_SKIP() << "needs vcan0 (runs in bridge.transport_socketcan)";
  }
  OpenResult a = OpenPort("socketcan:vcan0");
  OpenResult b = OpenPort("socketcan:vcan0");
  ASSERT_NE(a.port, nullptr) << a.error;
  ASSERT_NE(b.port, nullptr) << b.error;
  ASSERT_EQ(a.port->Send(Data(0x123, {1})), PortStatus::kOk);
  Frame got;
  ASSERT_EQ(b.port->Receive(&got, kWaitUs), PortStatus::kOk);
  // WHEN the interface goes down
  if (std::system("ip link set vcan0 down") != 0) GTEST_SKIP() << "cannot take vcan0 down here";
  struct Up {
    ~Up() { (void)std::system("ip link set vcan0 up"); }
  } up_again;
  // THEN a waiting receiver is told (not a timeout), and so is a sender, with the errno text
  const PortStatus rx = b.port->Receive(&got, kWaitUs);
  EXPECT_EQ(rx, PortStatus::kClosed) << ToString(rx) << ": " << b.port->LastError();
  EXPECT_NE(b.port->LastError().find("Network is down"), std::string::npos) << b.port->LastError();
  const PortStatus tx = a.port->Send(Data(0x124, {2}));
  EXPECT_EQ(tx, PortStatus::kClosed) << ToString(tx) << ": " << a.port->LastError();
  EXPECT_NE(a.port->LastError().find("socketcan:vcan0: send"), std::string::npos)
      << a.port->LastError();
  // WHEN it is back up: the same ports carry frames again (nothing reopened)
  ASSERT_EQ(std::system("ip link set vcan0 up"), 0);
  ASSERT_EQ(a.port->Send(Data(0x125, {3})), PortStatus::kOk) << a.port->LastError();
  ASSERT_EQ(b.port->Receive(&got, kWaitUs), PortStatus::kOk) << b.port->LastError();
  EXPECT_EQ(got.id, 0x125u);
}

}  // namespace
}  // namespace halemu::bridge
