#include "protocol/can/can_frame.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace imp::proto {
namespace {

TEST(CanFrame, HasTheSixteenByteLayoutOfLinuxCanFrame) {
  CanFrame f;
  f.can_id = 0x11223344U;
  f.len = 5;
  f.len8_dlc = 9;
  f.data = {0xA0, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5, 0xA6, 0xA7};
  std::array<unsigned char, 16> bytes{};
  std::memcpy(bytes.data(), &f, sizeof(f));
  std::uint32_t id = 0;
  std::memcpy(&id, bytes.data(), 4);
  EXPECT_EQ(id, 0x11223344U);  // host byte order, as the kernel keeps it
  EXPECT_EQ(bytes[4], 5);
  EXPECT_EQ(bytes[5], 0);
  EXPECT_EQ(bytes[6], 0);
  EXPECT_EQ(bytes[7], 9);
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_EQ(bytes[8 + i], 0xA0 + i) << i;
}

TEST(CanFrame, SeparatesTheIdentifierFromTheFlagBits) {
  CanFrame f;
  f.can_id = 0x123U;
  EXPECT_EQ(f.id(), 0x123U);
  EXPECT_TRUE(f.is_standard_data());
  f.can_id = 0x1ABCDE12U | kCanEffFlag;
  EXPECT_TRUE(f.is_extended());
  EXPECT_EQ(f.id(), 0x1ABCDE12U);
  EXPECT_FALSE(f.is_standard_data());
  f.can_id = 0x7FFU | kCanRtrFlag;
  EXPECT_TRUE(f.is_remote());
  EXPECT_EQ(f.id(), 0x7FFU);
  EXPECT_FALSE(f.is_standard_data());
  f.can_id = kCanErrFlag | can_error::kBusOff;
  EXPECT_TRUE(f.is_error());
  EXPECT_FALSE(f.is_standard_data());
  // A standard frame's id is 11 bits even when stray upper bits are set.
  f.can_id = 0x0000F801U;
  EXPECT_EQ(f.id(), 0x001U);
}

TEST(CanFrame, MakeStandardFrameMasksTheIdAndCutsThePayloadAtEightBytes) {
  const std::array<std::uint8_t, 10> ten{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const CanFrame f = make_standard_frame(0x0FFFU, ten);
  EXPECT_EQ(f.can_id, 0x7FFU);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[7], 8);
  const std::array<std::uint8_t, 3> three{7, 8, 9};
  const CanFrame g = make_standard_frame(0x10, three);
  EXPECT_EQ(g.len, 3);
  ASSERT_EQ(g.payload().size(), 3u);
  EXPECT_EQ(g.payload()[2], 9);
  EXPECT_EQ(g.data[3], 0) << "unused payload bytes are zero";
  CanFrame bad = g;
  bad.len = 200;
  EXPECT_EQ(bad.payload().size(), 8u) << "a corrupt len never reads past the data";
}

}  // namespace
}  // namespace imp::proto
