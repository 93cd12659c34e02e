#include "host/segmentation/segmenter.hpp"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/host/segmentation/synthetic_scene.hpp"

namespace imp::host {
namespace {

using test::SyntheticFrame;

// Pixels of `a` that are also in `b`.
std::size_t overlap(const Mask& a, const Mask& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i)
    n += (a.data[i] != 0 && b.data[i] != 0);
  return n;
}

// Pixels of `truth` within `reach` px (Chebyshev) of a pixel of `near` that `result` misses.
std::size_t missed_near(const Mask& result, const Mask& truth, const Mask& near, int reach) {
  std::size_t n = 0;
  for (int v = 0; v < truth.height; ++v) {
    for (int u = 0; u < truth.width; ++u) {
      const std::size_t i = truth.index(u, v);
      if (truth.data[i] == 0 || result.data[i] != 0) continue;
      bool close = false;
      for (int dv = -reach; dv <= reach && !close; ++dv) {
        for (int du = -reach; du <= reach && !close; ++du) {
          const int uu = u + du;
          const int vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= truth.width || vv >= truth.height) continue;
          close = near.data[near.index(uu, vv)] != 0;
        }
      }
      n += close;
    }
  }
  return n;
}

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(SegmentationConfig, DefaultsAreUsable) {
  const SegmentationConfig c;
  EXPECT_NO_THROW(Segmenter{c});
}

TEST(SegmentationConfig, InconsistentValuesNameTheField) {
  SegmentationConfig c;
  c.downsample = 0;
  EXPECT_NE(thrown_message([&] { Segmenter s(c); }).find("downsample"), std::string::npos);
  c = SegmentationConfig{};
  c.prior.depth_range_m = {1.0, 0.5};
  EXPECT_NE(thrown_message([&] { Segmenter s(c); }).find("depth_range_m"), std::string::npos);
  c = SegmentationConfig{};
  c.keep_component_fraction = 1.5;
  EXPECT_NE(thrown_message([&] { Segmenter s(c); }).find("keep_component_fraction"),
            std::string::npos);
  c = SegmentationConfig{};
  c.lightness_weight = 1.5;
  EXPECT_NE(thrown_message([&] { Segmenter s(c); }).find("lightness_weight"), std::string::npos);
  c = SegmentationConfig{};
  c.refine_colour_sigma = -1.0;
  EXPECT_NE(thrown_message([&] { Segmenter s(c); }).find("refine_colour_sigma"),
            std::string::npos);
}

TEST(SegmentationConfig, ReadsTomlAndReportsBadKeys) {
  SegmentationConfig c;
  config::load_string(
      "downsample = 2\nlightness_weight = 0.5\nrefine_colour_sigma = 0\n"
      "[prior]\nkind = \"base_box\"\ndepth_range_m = [0.3, 1.5]\n",
      "seg.toml", [&](config::Section& s) { bind(s, c); });
  EXPECT_EQ(c.downsample, 2);
  EXPECT_DOUBLE_EQ(c.lightness_weight, 0.5);
  EXPECT_DOUBLE_EQ(c.refine_colour_sigma, 0.0);
  EXPECT_EQ(c.prior.kind, SegmentationPrior::Kind::kBaseBox);
  EXPECT_DOUBLE_EQ(c.prior.depth_range_m[1], 1.5);

  SegmentationConfig d;
  const std::string unknown = thrown_message([&] {
    config::load_string("downsampel = 2\n", "seg.toml", [&](config::Section& s) { bind(s, d); });
  });
  EXPECT_NE(unknown.find("seg.toml"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("downsampel"), std::string::npos) << unknown;
  const std::string empty = thrown_message([&] {
    config::load_string("[prior]\ndepth_range_m = [2.0, 1.0]\n", "seg.toml",
                        [&](config::Section& s) { bind(s, d); });
  });
  EXPECT_NE(empty.find("depth_range_m"), std::string::npos) << empty;
}

TEST(Segmenter, RejectsAnEmptyFrame) {
  Segmenter seg{SegmentationConfig{}};
  RgbdFrame frame;
  frame.camera.intrinsics.width = 0;
  frame.camera.intrinsics.height = 0;
  Mask out;
  const std::string msg = thrown_message([&] { (void)seg.segment(frame, out); });
  EXPECT_NE(msg.find("0x0"), std::string::npos) << msg;
}

TEST(Segmenter, RejectsBuffersThatDoNotMatchTheFrameSize) {
  Segmenter seg{SegmentationConfig{}};
  RgbdFrame frame;  // 640x480 by default
  frame.depth.assign(640 * 480, 500);
  frame.bgr.assign(3 * 320 * 240, 0);
  Mask out;
  const std::string msg = thrown_message([&] { (void)seg.segment(frame, out); });
  EXPECT_NE(msg.find("colour bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::to_string(3 * 640 * 480)), std::string::npos) << msg;
}

TEST(Segmenter, ReportsLostWhenNothingLiesInTheDepthRange) {
  SegmentationConfig c;
  c.prior.depth_range_m = {5.0, 6.0};  // the scene is within 1.5 m
  Segmenter seg(c);
  test::SyntheticScene sc;
  const SyntheticFrame f = test::render(sc);
  Mask out;
  const SegmentationResult r = seg.segment(f.frame, out);
  EXPECT_EQ(r.state, SegmentationState::kLost);
  EXPECT_EQ(out.count(), 0U);
  EXPECT_EQ(out.width, 640);
}

// The default prior (a base-frame box around the balloon) finds the balloon without help.
SegmentationConfig box_prior_config() {
  SegmentationConfig c;
  c.prior.kind = SegmentationPrior::Kind::kBaseBox;
  c.prior.box_min_base_m = {0.14, -0.10, 0.085};
  c.prior.box_max_base_m = {0.38, 0.15, 0.20};
  return c;
}

TEST(Segmenter, InitialisesFromABaseFrameBoxWithoutTheArm) {
  Segmenter seg(box_prior_config());
  test::SyntheticScene sc;
  const SyntheticFrame f = test::render(sc);
  Mask out;
  const SegmentationResult r = seg.segment(f.frame, out);
  EXPECT_EQ(r.state, SegmentationState::kInitialised);
  const double iou = intersection_over_union(out, f.object);
  std::printf("initialised from the box, no arm: IoU %.4f, %zu px\n", iou, r.area_px);
  EXPECT_GE(iou, 0.97);
}

TEST(Segmenter, InitialisesFromAnImageRegionWithTheArmInFront) {
  SegmentationConfig c;
  c.prior.kind = SegmentationPrior::Kind::kImageRegion;
  test::SyntheticScene sc;
  sc.robot = test::default_arm(sc, 0.03, -0.3);
  const SyntheticFrame f = test::render(sc);
  // The region: the true balloon's bounding box grown by 25 px (what an operator would draw
  // once, or a detector would give).
  int u0 = f.object.width, v0 = f.object.height, u1 = 0, v1 = 0;
  for (int v = 0; v < f.object.height; ++v) {
    for (int u = 0; u < f.object.width; ++u) {
      if (f.object.at(u, v)) {
        u0 = std::min(u0, u);
        u1 = std::max(u1, u);
        v0 = std::min(v0, v);
        v1 = std::max(v1, v);
      }
    }
  }
  c.prior.region_px = {u0 - 25.0, v0 - 25.0, u1 + 25.0, v1 + 25.0};
  c.prior.depth_range_m = {0.3, 0.9};
  Segmenter seg(c);
  Mask out;
  const SegmentationResult r = seg.segment(f.frame, out);
  EXPECT_EQ(r.state, SegmentationState::kInitialised);
  const double iou = intersection_over_union(out, f.object);
  std::printf("initialised from an image region, arm hides %.0f %%: IoU %.4f\n",
              100.0 * f.occluded_fraction, iou);
  EXPECT_GE(iou, 0.97);
  EXPECT_LT(static_cast<double>(overlap(out, f.robot)),
            0.01 * static_cast<double>(f.robot.count()));
}

// A breathing balloon with the arm sweeping across it, hiding 30 % or more: every frame's mask
// against the ray-cast truth, and the robot never labelled object. Where the arm crosses the
// balloon's outline, a 1–2 px sliver of the rim shows past its edge, mostly without depth and
// sometimes cut off from the rest of the balloon (frame 9 here): the mask keeps it.
TEST(Segmenter, TracksABreathingBalloonBehindTheArmWithIouAbove097) {
  const auto frames = test::breathing_sequence(20, 7);
  Segmenter seg(box_prior_config());
  Mask out;
  double worst = 1.0;
  double max_occluded = 0.0;
  std::size_t most_missed_by_arm = 0;
  for (const SyntheticFrame& f : frames) {
    const SegmentationResult r = seg.segment(f.frame, out);
    const double iou = intersection_over_union(out, f.object);
    worst = std::min(worst, iou);
    max_occluded = std::max(max_occluded, f.occluded_fraction);
    const std::size_t missed = missed_near(out, f.object, f.robot, 4);
    most_missed_by_arm = std::max(most_missed_by_arm, missed);
    EXPECT_LE(missed, 10U) << "frame " << f.frame.sequence
                           << ": object pixels within 4 px of the arm labelled background";
    EXPECT_NE(r.state, SegmentationState::kLost) << "frame " << f.frame.sequence;
    EXPECT_GE(iou, 0.97) << "frame " << f.frame.sequence << ", arm hides "
                         << 100.0 * f.occluded_fraction << " %";
    EXPECT_LT(static_cast<double>(overlap(out, f.robot)),
              0.005 * static_cast<double>(f.robot.count()))
        << "frame " << f.frame.sequence;
  }
  std::printf(
      "synthetic sequence: %zu frames, arm hides up to %.0f %%, worst IoU %.4f, at most %zu "
      "object pixels within 4 px of the arm missed\n",
      frames.size(), 100.0 * max_occluded, worst, most_missed_by_arm);
  EXPECT_GE(max_occluded, 0.30);
}

TEST(Segmenter, LosesTheObjectWhenItLeavesTheViewAndFindsItAgain) {
  Segmenter seg(box_prior_config());
  test::SyntheticScene sc;
  const SyntheticFrame with = test::render(sc);
  test::SyntheticScene gone = sc;
  gone.balloon_centre_base_m.y() = 3.0;  // out of view; the table and wall stay
  const SyntheticFrame without = test::render(gone, 1, 33'333'333);
  Mask out;
  EXPECT_EQ(seg.segment(with.frame, out).state, SegmentationState::kInitialised);
  const SegmentationResult lost = seg.segment(without.frame, out);
  EXPECT_EQ(lost.state, SegmentationState::kLost);
  EXPECT_EQ(out.count(), 0U);
  const SegmentationResult again = seg.segment(with.frame, out);
  EXPECT_EQ(again.state, SegmentationState::kInitialised);
  EXPECT_GE(intersection_over_union(out, with.object), 0.97);
}

TEST(Segmenter, ReinitialisesAfterReset) {
  Segmenter seg(box_prior_config());
  test::SyntheticScene sc;
  const SyntheticFrame f = test::render(sc);
  Mask out;
  EXPECT_EQ(seg.segment(f.frame, out).state, SegmentationState::kInitialised);
  EXPECT_EQ(seg.segment(f.frame, out).state, SegmentationState::kTracked);
  seg.reset();
  EXPECT_EQ(seg.segment(f.frame, out).state, SegmentationState::kInitialised);
}

}  // namespace
}  // namespace imp::host
