// The SocketCAN backend. Argument checks run everywhere. The tests that need the kernel run
// where AF_CAN exists and a virtual CAN interface is up (IMP_TEST_CAN_INTERFACE, default vcan0:
//   sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0
// ) and skip with the reason elsewhere.
#include "target/bus/socketcan_bus.hpp"

#include <gtest/gtest.h>
#include <net/if.h>
#include <poll.h>

#include <array>
#include <cstdlib>
#include <string>

namespace imp::bus {
namespace {

std::string test_interface() {
  const char* env = std::getenv("IMP_TEST_CAN_INTERFACE");
  return env != nullptr && *env != '\0' ? env : "vcan0";
}

proto::CanFrame data_frame(std::uint32_t id, std::uint8_t first) {
  proto::CanFrame f;
  f.can_id = id;
  f.len = 6;
  f.data[0] = first;
  return f;
}

BusStatus receive_within(SocketCanBus& bus, proto::CanFrame& f, int timeout_ms) {
  struct pollfd p {
    bus.fd(), POLLIN, 0
  };
  (void)::poll(&p, 1, timeout_ms);
  return bus.receive(f);
}

TEST(SocketCanBus, RejectsAnOverlongInterfaceNameOnEveryKernel) {
  const std::array<std::uint32_t, 1> ids{0};
  auto r = SocketCanBus::open("can-interface-name-too-long", ids);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("longer than 15 characters"), std::string::npos) << r.error;
  auto empty = SocketCanBus::open("", ids);
  EXPECT_FALSE(empty.ok());
  EXPECT_NE(empty.error.find("empty"), std::string::npos) << empty.error;
}

TEST(SocketCanBus, RejectsReplyIdsThatAreNotStandardOrTooMany) {
  const std::array<std::uint32_t, 2> ids{0x001, 0x800};
  auto r = SocketCanBus::open("can0", ids);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("reply id 2048"), std::string::npos) << r.error;
  std::array<std::uint32_t, SocketCanBus::kMaxFilters + 1> many{};
  auto m = SocketCanBus::open("can0", many);
  EXPECT_FALSE(m.ok());
  EXPECT_NE(m.error.find("65 reply ids"), std::string::npos) << m.error;
}

TEST(SocketCanBus, WithoutAfCanOpeningFailsNamingTheMissingAddressFamily) {
  std::string why;
  if (SocketCanBus::af_can_supported(&why)) {
    GTEST_SKIP() << "this kernel has AF_CAN; the no-AF_CAN path cannot be exercised here";
  }
  const std::array<std::uint32_t, 1> ids{0};
  auto r = SocketCanBus::open("can0", ids);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("AF_CAN not supported by this kernel"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("'can0'"), std::string::npos) << r.error;
  EXPECT_NE(why.find("AF_CAN not supported by this kernel"), std::string::npos) << why;
}

// ---- tests that need AF_CAN and a (virtual) CAN interface ----------------------------------

class SocketCanOnInterface : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!SocketCanBus::af_can_supported(&why)) GTEST_SKIP() << why;
    iface_ = test_interface();
    if (::if_nametoindex(iface_.c_str()) == 0) {
      GTEST_SKIP() << "no CAN interface '" << iface_
                   << "' (sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && "
                      "sudo ip link set up vcan0, or set IMP_TEST_CAN_INTERFACE)";
    }
  }
  std::string iface_;
};

TEST_F(SocketCanOnInterface, CommandsAndRepliesTravelBetweenTwoSocketsThroughTheFilters) {
  const std::array<std::uint32_t, 1> host_ids{0x000};
  const std::array<std::uint32_t, 2> motor_ids{0x001, 0x002};
  auto host = SocketCanBus::open(iface_, host_ids);
  ASSERT_TRUE(host.ok()) << host.error;
  auto motors = SocketCanBus::open(iface_, motor_ids);
  ASSERT_TRUE(motors.ok()) << motors.error;

  ASSERT_EQ(host.bus->send(data_frame(0x002, 42)), BusStatus::kOk);
  proto::CanFrame f;
  ASSERT_EQ(receive_within(*motors.bus, f, 1000), BusStatus::kOk);
  EXPECT_EQ(f.id(), 0x002u);
  EXPECT_EQ(f.data[0], 42);

  // The host hears replies on id 0 only: not id 5, not an extended or remote frame with id 0.
  ASSERT_EQ(motors.bus->send(data_frame(0x005, 1)), BusStatus::kOk);
  ASSERT_EQ(motors.bus->send(data_frame(0x000 | proto::kCanEffFlag, 2)), BusStatus::kOk);
  ASSERT_EQ(motors.bus->send(data_frame(0x000 | proto::kCanRtrFlag, 3)), BusStatus::kOk);
  ASSERT_EQ(motors.bus->send(data_frame(0x000, 4)), BusStatus::kOk);
  ASSERT_EQ(receive_within(*host.bus, f, 1000), BusStatus::kOk);
  EXPECT_EQ(f.can_id, 0x000u);
  EXPECT_EQ(f.data[0], 4);
  EXPECT_EQ(host.bus->receive(f), BusStatus::kEmpty) << "own frames and others are filtered";
  EXPECT_EQ(host.bus->counters().sent, 1u);
  EXPECT_EQ(host.bus->counters().received, 1u);
}

TEST_F(SocketCanOnInterface, OpeningAMissingInterfaceNamesIt) {
  const std::array<std::uint32_t, 1> ids{0};
  auto r = SocketCanBus::open("impnocan9", ids);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("'impnocan9' not found"), std::string::npos) << r.error;
}

TEST_F(SocketCanOnInterface, OpeningANonCanInterfaceIsRefused) {
  const std::array<std::uint32_t, 1> ids{0};
  auto r = SocketCanBus::open("lo", ids);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("not a CAN interface"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace imp::bus
