// SPDX-License-Identifier: MIT
// How the transports report a bus that goes away, without CAN: the batch send every port
// shares (chunks, refusals, a failure part way), the send retry of the SocketCAN port (a full
// queue waited on for a bounded time, then reported; an interface down reported at once, not
// swallowed) driven by fake system calls, the errno classes, and the userspace bus's stopped
// hub seen by both kinds of member on send and on receive. The same on a real vcan0 taken
// down and up: SocketCanInterop.* in transport_conformance_test (bridge.transport_socketcan).
#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "../../bridge/transport/src/internal.hpp"
#include "halemu/bridge/port.hpp"
#include "halemu/bridge/userspace_bus.hpp"

namespace halemu::bridge {
namespace {

Frame Classic(uint32_t id) {
  Frame f;
  f.id = id;
  f.len = 2;
  f.data[0] = static_cast<uint8_t>(id);
  return f;
}

/// A port that only has a name (SendInChunks asks for it to describe a refusal).
class NamedPort final : public Port {
 public:
  PortStatus Send(const Frame&) override { return PortStatus::kOk; }
  PortStatus SendBatch(const Frame*, size_t, size_t*) override { return PortStatus::kOk; }
  PortStatus Receive(Frame*, int64_t) override { return PortStatus::kTimeout; }
  PortStatus ReceiveBatch(Frame*, size_t, size_t*, int64_t) override {
    return PortStatus::kTimeout;
  }
  PortStatus SetFilters(const std::vector<Filter>&) override { return PortStatus::kOk; }
  std::string Name() const override { return "fake:bus0"; }
  bool SupportsFd() const override { return false; }
  bool CanSendErrorFrames() const override { return false; }
  uint64_t DroppedCount() const override { return 0; }
};

/// What a fake sender was given: the first identifier and size of each chunk.
struct Chunks {
  std::vector<uint32_t> first_ids;
  std::vector<size_t> sizes;
};

TEST(SendInChunks, SplitsABatchIntoChunksInOrder) {
  std::vector<Frame> frames;
  for (uint32_t i = 0; i < 150; ++i) frames.push_back(Classic(i));
  NamedPort port;
  Chunks chunks;
  std::string error;
  size_t sent = 0;
  const PortStatus st =
      detail::SendInChunks(port, frames.data(), frames.size(), 64, false, "no FD here", &error,
                           &sent, [&](const Frame* chunk, size_t n, size_t* done) {
                             chunks.first_ids.push_back(chunk[0].id);
                             chunks.sizes.push_back(n);
                             *done = n;
                             return PortStatus::kOk;
                           });
  EXPECT_EQ(st, PortStatus::kOk);
  EXPECT_EQ(sent, 150u);
  // 150 = 64 + 64 + 22, each chunk starting where the last ended
  EXPECT_EQ(chunks.sizes, (std::vector<size_t>{64, 64, 22}));
  EXPECT_EQ(chunks.first_ids, (std::vector<uint32_t>{0, 64, 128}));
  EXPECT_TRUE(error.empty());
}

TEST(SendInChunks, AnInvalidFrameStopsTheBatchAfterTheFramesBeforeIt) {
  std::vector<Frame> frames;
  for (uint32_t i = 0; i < 100; ++i) frames.push_back(Classic(i));
  frames[70].len = 9;  // a classic frame carries at most 8 bytes
  NamedPort port;
  Chunks chunks;
  std::string error;
  size_t sent = 0;
  const PortStatus st =
      detail::SendInChunks(port, frames.data(), frames.size(), 64, false, "x", &error, &sent,
                           [&](const Frame*, size_t n, size_t* done) {
                             chunks.sizes.push_back(n);
                             *done = n;
                             return PortStatus::kOk;
                           });
  EXPECT_EQ(st, PortStatus::kInvalidFrame);
  EXPECT_EQ(sent, 70u);
  EXPECT_EQ(chunks.sizes, (std::vector<size_t>{64, 6}));
  // the frame's own problem, as ValidateFrame words it
  EXPECT_EQ(error, ValidateFrame(frames[70]));
  EXPECT_FALSE(error.empty());
}

TEST(SendInChunks, AnFdFrameOnAClassicPortIsRefusedNamingThePort) {
  std::vector<Frame> frames{Classic(1), Classic(2), Classic(3), Classic(4)};
  frames[2].flags = kFrameFd;
  NamedPort port;
  std::string error;
  size_t sent = 0;
  size_t put_frames = 0;
  const PortStatus st = detail::SendInChunks(port, frames.data(), frames.size(), 64, false,
                                             "FD frame on a classic port", &error, &sent,
                                             [&](const Frame*, size_t n, size_t* done) {
                                               put_frames += n;
                                               *done = n;
                                               return PortStatus::kOk;
                                             });
  EXPECT_EQ(st, PortStatus::kUnsupported);
  EXPECT_EQ(sent, 2u);
  EXPECT_EQ(put_frames, 2u);
  EXPECT_EQ(error, "fake:bus0: FD frame on a classic port");
}

TEST(SendInChunks, AFailurePartWayCountsOnlyWhatWentOut) {
  std::vector<Frame> frames;
  for (uint32_t i = 0; i < 100; ++i) frames.push_back(Classic(i));
  NamedPort port;
  std::string error;
  size_t sent = 0;
  int calls = 0;
  // the second chunk gets 10 frames out, then the bus goes away
  const PortStatus st =
      detail::SendInChunks(port, frames.data(), frames.size(), 64, false, "x", &error, &sent,
                           [&](const Frame*, size_t n, size_t* done) {
                             if (++calls == 1) {
                               *done = n;
                               return PortStatus::kOk;
                             }
                             *done = 10;
                             return PortStatus::kClosed;
                           });
  EXPECT_EQ(st, PortStatus::kClosed);
  EXPECT_EQ(sent, 74u);
  EXPECT_EQ(calls, 2);
}

TEST(StatusOfErrno, InterfaceDownOrGoneIsClosedAnythingElseAnIoError) {
  for (int e : {ENETDOWN, ENODEV, ENXIO, EPIPE, ECONNRESET}) {
    EXPECT_EQ(detail::StatusOfErrno(e), PortStatus::kClosed) << std::strerror(e);
  }
  for (int e : {EIO, EINVAL, ENOBUFS, EAGAIN, EMSGSIZE}) {
    EXPECT_EQ(detail::StatusOfErrno(e), PortStatus::kIoError) << std::strerror(e);
  }
}

/// A scripted system call: each entry is a return value (>= 0: frames sent) or -errno.
struct ScriptedCall {
  explicit ScriptedCall(std::vector<long> steps, long then = 0)
      : script(std::move(steps)), repeat_last(then) {}
  std::vector<long> script;
  size_t next = 0;
  long repeat_last;          // after the script: this, forever
  std::vector<size_t> from;  // the start argument of each call
  long operator()(size_t start) {
    from.push_back(start);
    const long r = next < script.size() ? script[next++] : repeat_last;
    if (r >= 0) return r;
    errno = static_cast<int>(-r);
    return -1;
  }
};

TEST(SendRetrying, PartialSendsAndInterruptionsGoOnUntilAllAreOut) {
  ScriptedCall call({3, -EINTR, 2, 5});
  int waits = 0;
  size_t done = 0;
  int err = -1;
  const PortStatus st = detail::SendRetrying(10, &done, 100000, &err, call, [&] { ++waits; });
  EXPECT_EQ(st, PortStatus::kOk);
  EXPECT_EQ(done, 10u);
  EXPECT_EQ(err, 0);
  EXPECT_EQ(waits, 0);
  // each call starts at the first frame not yet out
  EXPECT_EQ(call.from, (std::vector<size_t>{0, 3, 3, 5}));
}

TEST(SendRetrying, AFullQueueThatDrainsIsWaitedOn) {
  ScriptedCall call({4, -ENOBUFS, -ENOBUFS, -EAGAIN, 6});
  int waits = 0;
  size_t done = 0;
  int err = -1;
  const PortStatus st = detail::SendRetrying(10, &done, 1000000, &err, call, [&] { ++waits; });
  EXPECT_EQ(st, PortStatus::kOk);
  EXPECT_EQ(done, 10u);
  EXPECT_EQ(waits, 3);
}

TEST(SendRetrying, AQueueThatStaysFullIsReportedNotWaitedOnForever) {
  // nothing ever drains (a bus off, nobody acknowledging): before, this waited forever
  ScriptedCall call({2}, -ENOBUFS);
  int waits = 0;
  size_t done = 0;
  int err = 0;
  const PortStatus st = detail::SendRetrying(8, &done, 5000, &err, call, [&] {
    ++waits;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  EXPECT_EQ(st, PortStatus::kIoError);
  EXPECT_EQ(err, ENOBUFS);
  EXPECT_EQ(done, 2u);
  EXPECT_GE(waits, 1);
}

TEST(SendRetrying, AnInterfaceDownIsReportedAtOnceAsClosed) {
  ScriptedCall call({5, -ENETDOWN});
  int waits = 0;
  size_t done = 0;
  int err = 0;
  const PortStatus st = detail::SendRetrying(10, &done, 100000, &err, call, [&] { ++waits; });
  EXPECT_EQ(st, PortStatus::kClosed);
  EXPECT_EQ(err, ENETDOWN);
  EXPECT_EQ(done, 5u);
  EXPECT_EQ(waits, 0);
  EXPECT_EQ(call.from.size(), 2u);  // no retry
}

// ---- the userspace bus: the hub going away is reported, on send and on receive ----

std::string TempDir() {
  char tmpl[] = "/tmp/halemu-transport-err-XXXXXX";
  const char* dir = mkdtemp(tmpl);
  return dir != nullptr ? dir : "/tmp";
}

TEST(UserspaceBusLoss, AStoppedHubIsClosedForBothKindsOfMemberWithAReason) {
  const std::string dir = TempDir();
  UserspaceBusHub hub(dir + "/bus.sock");
  std::string error;
  ASSERT_TRUE(hub.Start(&error)) << error;
  std::unique_ptr<Port> local = hub.OpenLocalPort({}, &error);
  ASSERT_NE(local, nullptr) << error;
  OpenResult member = OpenPort("userspace:" + hub.path());
  ASSERT_NE(member.port, nullptr) << member.error;
  for (int i = 0; i < 500 && hub.Stats().members < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // the bus works
  ASSERT_EQ(local->Send(Classic(0x123)), PortStatus::kOk);
  Frame got;
  ASSERT_EQ(member.port->Receive(&got, 2000000), PortStatus::kOk);
  EXPECT_EQ(got.id, 0x123u);
  // WHEN the hub stops
  hub.Stop();
  // THEN the socket member's receive ends (not a timeout) and its send fails, with a reason
  const PortStatus rx = member.port->Receive(&got, 2000000);
  EXPECT_EQ(rx, PortStatus::kClosed) << ToString(rx) << ": " << member.port->LastError();
  const PortStatus tx = member.port->Send(Classic(0x124));
  EXPECT_EQ(tx, PortStatus::kClosed) << ToString(tx) << ": " << member.port->LastError();
  EXPECT_NE(member.port->LastError().find(hub.path()), std::string::npos)
      << member.port->LastError();
  // and the hub's own member is told the hub stopped, on send and on receive
  EXPECT_EQ(local->Send(Classic(0x125)), PortStatus::kClosed);
  EXPECT_NE(local->LastError().find("the bus hub stopped"), std::string::npos)
      << local->LastError();
  EXPECT_EQ(local->Receive(&got, 1000), PortStatus::kClosed);
  local.reset();
  member.port.reset();
  rmdir(dir.c_str());
}

}  // namespace
}  // namespace halemu::bridge
