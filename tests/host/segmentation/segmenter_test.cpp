#include "host/segmentation/segmenter.hpp"

#include <gtest/gtest.h>

namespace imp::host {
namespace {

TEST(SegmentationConfig, DefaultsAreUsable) {
  const SegmentationConfig c;
  EXPECT_NO_THROW(Segmenter{c});
}

}  // namespace
}  // namespace imp::host
