#include "target/bus/unix_can_bus.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/concurrency_probe.hpp"
#include "tests/target/bus/temp_dir.hpp"

namespace imp::bus {
namespace {

proto::CanFrame frame_with(std::uint32_t id, std::uint8_t seed) {
  proto::CanFrame f;
  f.can_id = id;
  f.len = 8;
  for (std::size_t i = 0; i < 8; ++i)
    f.data[i] = static_cast<std::uint8_t>(seed + i);
  return f;
}

// Waits (outside any real-time path) until a frame arrives or `timeout_ms` passes.
BusStatus receive_within(CanBus& bus, int fd, proto::CanFrame& frame, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    const BusStatus st = bus.receive(frame);
    if (st != BusStatus::kEmpty) return st;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return BusStatus::kEmpty;
    struct pollfd p {
      fd, POLLIN, 0
    };
    (void)::poll(&p, 1, static_cast<int>(left.count()));
  }
}

using test::TempDir;

TEST(UnixCanBus, SocketPairCarriesFramesBothWaysInOrderAndByteForByte) {
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  for (std::uint8_t i = 0; i < 20; ++i) {
    ASSERT_EQ(pair.a->send(frame_with(0x100U + i, i)), BusStatus::kOk);
  }
  ASSERT_EQ(pair.b->send(frame_with(0x7FF, 200)), BusStatus::kOk);
  for (std::uint8_t i = 0; i < 20; ++i) {
    proto::CanFrame f;
    ASSERT_EQ(pair.b->receive(f), BusStatus::kOk) << int(i);
    EXPECT_EQ(f, frame_with(0x100U + i, i)) << int(i);
  }
  proto::CanFrame f;
  EXPECT_EQ(pair.b->receive(f), BusStatus::kEmpty);
  ASSERT_EQ(pair.a->receive(f), BusStatus::kOk);
  EXPECT_EQ(f.data[7], 207);
  EXPECT_EQ(pair.a->counters().sent, 20u);
  EXPECT_EQ(pair.b->counters().received, 20u);
  EXPECT_EQ(pair.a->counters().received, 1u);
}

TEST(UnixCanBus, ReceiveOnAnEmptyBusReturnsEmptyAndLeavesTheFrameAlone) {
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  proto::CanFrame f = frame_with(0x55, 1);
  EXPECT_EQ(pair.a->receive(f), BusStatus::kEmpty);
  EXPECT_EQ(f, frame_with(0x55, 1));
  EXPECT_EQ(pair.a->counters().received, 0u);
  EXPECT_EQ(pair.a->counters().rx_errors, 0u);
}

TEST(UnixCanBus, AFullSocketBufferReturnsWouldBlockAndIsCountedWithoutBlocking) {
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  // Nobody reads b: sending must eventually report a full buffer instead of waiting.
  std::uint64_t accepted = 0;
  BusStatus st = BusStatus::kOk;
  for (int i = 0; i < 1'000'000 && st == BusStatus::kOk; ++i) {
    st = pair.a->send(frame_with(1, 0));
    if (st == BusStatus::kOk) ++accepted;
  }
  ASSERT_EQ(st, BusStatus::kWouldBlock) << "after " << accepted << " frames";
  EXPECT_GT(accepted, 8u) << "one tick of 8 joints must fit";
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(pair.a->send(frame_with(1, 0)), BusStatus::kWouldBlock);
  EXPECT_EQ(pair.a->counters().tx_would_block, 5u);
  EXPECT_EQ(pair.a->counters().sent, accepted);
  EXPECT_EQ(pair.a->counters().tx_errors, 0u);
  // Draining makes room again, and every accepted frame is there.
  std::uint64_t drained = 0;
  proto::CanFrame f;
  while (pair.b->receive(f) == BusStatus::kOk)
    ++drained;
  EXPECT_EQ(drained, accepted);
  EXPECT_EQ(pair.a->send(frame_with(1, 0)), BusStatus::kOk);
}

TEST(UnixCanBus, PeerCloseIsDetectedOnReceiveAndSendAndCountedOnce) {
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  ASSERT_EQ(pair.b->send(frame_with(3, 3)), BusStatus::kOk);
  pair.b.reset();
  proto::CanFrame f;
  // A frame sent before the close is still delivered, then the close is seen.
  EXPECT_EQ(pair.a->receive(f), BusStatus::kOk);
  EXPECT_EQ(pair.a->receive(f), BusStatus::kClosed);
  EXPECT_EQ(pair.a->receive(f), BusStatus::kClosed);
  EXPECT_EQ(pair.a->send(frame_with(1, 0)), BusStatus::kClosed);
  EXPECT_EQ(pair.a->counters().peer_closed, 1u);
}

TEST(UnixCanBus, SendingToAClosedPeerReportsClosedWithoutSigpipe) {
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  pair.b->close();
  EXPECT_EQ(pair.b->send(frame_with(1, 0)), BusStatus::kClosed);
  // The process survives (no SIGPIPE) and the other end learns it on send.
  EXPECT_EQ(pair.a->send(frame_with(1, 0)), BusStatus::kClosed);
  EXPECT_EQ(pair.a->counters().peer_closed, 1u);
  EXPECT_EQ(pair.a->counters().sent, 0u);
}

TEST(UnixCanBus, AMessageOfTheWrongSizeIsAnErrorNotAFrame) {
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  const unsigned char eight[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_EQ(::send(pair.b->fd(), eight, sizeof(eight), 0), 8);
  unsigned char big[40] = {};
  ASSERT_EQ(::send(pair.b->fd(), big, sizeof(big), 0), 40);
  proto::CanFrame f = frame_with(9, 9);
  EXPECT_EQ(pair.a->receive(f), BusStatus::kError);
  EXPECT_EQ(pair.a->receive(f), BusStatus::kError);
  EXPECT_EQ(f, frame_with(9, 9));
  EXPECT_EQ(pair.a->counters().rx_malformed, 2u);
  EXPECT_EQ(pair.a->counters().rx_errors, 2u);
  EXPECT_EQ(pair.a->receive(f), BusStatus::kEmpty);
}

TEST(UnixCanBus, ErrorFramesAreDecodedIntoTheCounters) {
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  namespace e = proto::can_error;
  proto::CanFrame bus_off;
  bus_off.can_id = proto::kCanErrFlag | e::kBusOff;
  bus_off.len = 8;
  proto::CanFrame passive;
  passive.can_id = proto::kCanErrFlag | e::kController | e::kNoAck;
  passive.len = 8;
  passive.data[1] = e::kCtrlTxPassive | e::kCtrlRxOverflow;
  proto::CanFrame restarted;
  restarted.can_id = proto::kCanErrFlag | e::kRestarted;
  restarted.len = 8;
  for (const auto& f : {bus_off, passive, restarted, bus_off}) {
    ASSERT_EQ(pair.b->send(f), BusStatus::kOk);
  }
  ASSERT_EQ(pair.b->send(frame_with(0x10, 0)), BusStatus::kOk);
  proto::CanFrame f;
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(pair.a->receive(f), BusStatus::kErrorFrame) << i;
  EXPECT_EQ(pair.a->receive(f), BusStatus::kOk);
  const BusCounters& c = pair.a->counters();
  EXPECT_EQ(c.error_frames, 4u);
  EXPECT_EQ(c.bus_off_events, 2u);
  EXPECT_EQ(c.controller_problems, 1u);
  EXPECT_EQ(c.error_passive_events, 1u);
  EXPECT_EQ(c.rx_overflows, 1u);
  EXPECT_EQ(c.no_ack_errors, 1u);
  EXPECT_EQ(c.restarts, 1u);
  EXPECT_EQ(c.received, 1u) << "error frames are not data frames";
}

TEST(UnixCanBus, CarriesFramesBetweenTwoProcessesOverASocketPath) {
  IMP_SKIP_UNLESS_FORKED_CHILDREN_RUN();
  TempDir dir;
  const std::string path = dir.file("bus.sock");
  auto listener = UnixCanListener::listen(path);
  ASSERT_TRUE(listener.ok()) << listener.error;

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The far end: echo every frame back with id + 0x100, until the parent hangs up.
    auto bus = UnixCanBus::connect(path);
    if (!bus.ok()) ::_exit(2);
    int echoed = 0;
    while (true) {
      proto::CanFrame f;
      const BusStatus st = receive_within(*bus.bus, bus.bus->fd(), f, 5000);
      if (st == BusStatus::kClosed) break;
      if (st != BusStatus::kOk) ::_exit(3);
      f.can_id += 0x100;
      if (bus.bus->send(f) != BusStatus::kOk) ::_exit(4);
      ++echoed;
    }
    ::_exit(echoed == 50 ? 0 : 5);
  }

  auto accepted = listener.bus->accept(5000);
  ASSERT_TRUE(accepted.ok()) << accepted.error;
  UnixCanBus& bus = *accepted.bus;
  int matched = 0;
  for (std::uint8_t i = 0; i < 50; ++i) {
    ASSERT_EQ(bus.send(frame_with(i, i)), BusStatus::kOk);
    proto::CanFrame back;
    ASSERT_EQ(receive_within(bus, bus.fd(), back, 5000), BusStatus::kOk) << int(i);
    if (back == frame_with(0x100U + i, i)) ++matched;
  }
  EXPECT_EQ(matched, 50);
  bus.close();
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "2: connect, 3: receive, 4: send, 5: count";
}

TEST(UnixCanBus, ThePeerProcessDyingIsSeenAsClosed) {
  IMP_SKIP_UNLESS_FORKED_CHILDREN_RUN();
  TempDir dir;
  const std::string path = dir.file("dies.sock");
  auto listener = UnixCanListener::listen(path);
  ASSERT_TRUE(listener.ok()) << listener.error;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto bus = UnixCanBus::connect(path);
    ::_exit(bus.ok() ? 0 : 2);  // connects, then dies without closing anything itself
  }
  auto accepted = listener.bus->accept(5000);
  ASSERT_TRUE(accepted.ok()) << accepted.error;
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  proto::CanFrame f;
  EXPECT_EQ(receive_within(*accepted.bus, accepted.bus->fd(), f, 5000), BusStatus::kClosed);
  EXPECT_EQ(accepted.bus->counters().peer_closed, 1u);
}

TEST(UnixCanListener, ReportsPathsThatCannotBeUsed) {
  TempDir dir;
  const std::string long_path = dir.file(std::string(120, 'x'));
  auto too_long = UnixCanListener::listen(long_path);
  EXPECT_FALSE(too_long.ok());
  EXPECT_NE(too_long.error.find("at most 107"), std::string::npos) << too_long.error;

  const std::string regular = dir.file("not-a-socket");
  std::ofstream(regular) << "x";
  auto not_socket = UnixCanListener::listen(regular);
  EXPECT_FALSE(not_socket.ok());
  EXPECT_NE(not_socket.error.find("not a socket"), std::string::npos) << not_socket.error;

  const std::string live = dir.file("live.sock");
  auto first = UnixCanListener::listen(live);
  ASSERT_TRUE(first.ok()) << first.error;
  auto second = UnixCanListener::listen(live);
  EXPECT_FALSE(second.ok());
  EXPECT_NE(second.error.find("in use"), std::string::npos) << second.error;

  auto nobody = UnixCanBus::connect(dir.file("missing.sock"));
  EXPECT_FALSE(nobody.ok());
  EXPECT_NE(nobody.error.find("missing.sock"), std::string::npos) << nobody.error;
}

TEST(UnixCanListener, ReplacesAStaleSocketFileAndRemovesItsOwnOnDestruction) {
  TempDir dir;
  const std::string path = dir.file("stale.sock");
  {
    // Leave a socket file nobody listens on.
    const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
    ASSERT_GE(fd, 0);
    struct sockaddr_un addr {};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
    ::close(fd);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  {
    auto listener = UnixCanListener::listen(path);
    ASSERT_TRUE(listener.ok()) << listener.error;
    auto bus = UnixCanBus::connect(path);
    EXPECT_TRUE(bus.ok()) << bus.error;
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(UnixCanListener, AcceptTimesOutWithAMessageWhenNobodyConnects) {
  TempDir dir;
  auto listener = UnixCanListener::listen(dir.file("lonely.sock"));
  ASSERT_TRUE(listener.ok()) << listener.error;
  auto none = listener.bus->accept(20);
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.error.find("within 20 ms"), std::string::npos) << none.error;
}

}  // namespace
}  // namespace imp::bus
