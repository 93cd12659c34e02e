// Segmentation on frames from the simulator (tools/sim: MuJoCo world, CPU RGB-D renderer with the
// D435-like sensor model): the paper's scene, the balloon breathing between R = 0.10 and 0.11 m
// at 0.5 Hz, the arm swung sideways over it so that it hides a varying share of the balloon.
// Every frame's mask is compared with the renderer's ground-truth object label.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "host/segmentation/segmenter.hpp"
#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/renderer.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/world.hpp"

namespace imp::host {
namespace {

struct SimFrame {
  RgbdFrame frame;
  Mask object;
  Mask robot;
  double occluded_fraction = 0.0;
};

Mask label_mask(const sim::FrameGroundTruth& truth, int w, int h, sim::PixelLabel label) {
  Mask m;
  m.reshape(w, h);
  for (std::size_t i = 0; i < truth.label.size(); ++i) {
    if (truth.label[i] == static_cast<std::uint8_t>(label)) m.data[i] = Mask::kObject;
  }
  return m;
}

// `n` frames at 30 Hz; joint 0 (the base yaw) swings by ±`swing_rad` at 0.4 Hz so the forearm
// sweeps across the balloon 3 cm above its pole. A second renderer without the robot gives the
// balloon's unoccluded pixels, hence the occluded fraction.
std::vector<SimFrame> simulate(int n, double swing_rad) {
  const sim::Scenario sc;  // the paper's set-up (tools/sim/scenario.hpp defaults)
  sim::World world(sc);
  sim::Renderer renderer(sc.camera, sc.object, sc.scene);
  sim::Renderer bare(sc.camera, sc.object, sc.scene);
  const auto& g = sc.physics.gravity_m_s2;
  sim::GravityCompensation gravity(sim::resolved_urdf_path(sc.robot),
                                   Eigen::Vector3d(g[0], g[1], g[2]));
  const std::vector<double> q0(world.joint_positions().begin(), world.joint_positions().end());
  std::vector<double> q = q0;
  std::vector<double> qd(q.size(), 0.0);
  std::vector<double> tau(q.size(), 0.0);
  std::vector<SimFrame> frames;
  sim::SceneState state;
  RgbdFrame bare_frame;
  sim::FrameGroundTruth truth;
  sim::FrameGroundTruth bare_truth;
  for (int k = 0; k < n; ++k) {
    const double t_s = k / sc.camera.rate_hz;
    q[0] = q0[0] + swing_rad * std::sin(2.0 * std::numbers::pi * 0.4 * t_s);
    world.set_joint_state(q, qd);
    SimFrame f;
    world.render(renderer, static_cast<std::uint64_t>(k), f.frame, truth);
    world.scene_state(state);
    state.robot = {};
    bare.render(state, static_cast<std::uint64_t>(k), bare_frame, bare_truth);
    const int w = f.frame.width();
    const int h = f.frame.height();
    f.object = label_mask(truth, w, h, sim::PixelLabel::kObject);
    f.robot = label_mask(truth, w, h, sim::PixelLabel::kRobot);
    f.occluded_fraction = bare_truth.object_pixels == 0
                              ? 0.0
                              : 1.0 - static_cast<double>(truth.object_pixels) /
                                          static_cast<double>(bare_truth.object_pixels);
    frames.push_back(std::move(f));
    // Advance the clock to the next frame (the balloon breathes), the arm held by gravity
    // compensation.
    const auto next_ns = static_cast<std::int64_t>(std::llround((k + 1) / sc.camera.rate_hz * 1e9));
    while (world.now_ns() < next_ns) {
      gravity.torques(world.joint_positions(), tau);
      world.set_joint_torques(tau);
      world.step();
    }
  }
  return frames;
}

SegmentationConfig sim_config() {
  SegmentationConfig c;
  c.prior.kind = SegmentationPrior::Kind::kBaseBox;
  // Around the balloon (centre (0.26, 0.025, 0.08), R ≤ 0.11), above its platform, below the
  // tool tip's rest height (3 cm above the pole).
  c.prior.box_min_base_m = {0.14, -0.095, 0.085};
  c.prior.box_max_base_m = {0.38, 0.145, 0.19};
  c.prior.depth_range_m = {0.3, 1.5};
  return c;
}

std::size_t overlap(const Mask& a, const Mask& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i)
    n += (a.data[i] != 0 && b.data[i] != 0);
  return n;
}

void check_sequence(int n, double swing_rad) {
  const std::vector<SimFrame> frames = simulate(n, swing_rad);
  Segmenter seg(sim_config());
  Mask out;
  double worst = 1.0;
  std::uint64_t worst_frame = 0;
  double worst_occluded = 1.0;  // IoU over the frames where the arm hides ≥ 30 %
  int occluded_frames = 0;
  double max_occluded = 0.0;
  for (const SimFrame& f : frames) {
    const SegmentationResult r = seg.segment(f.frame, out);
    const double iou = intersection_over_union(out, f.object);
    if (iou < worst) {
      worst = iou;
      worst_frame = f.frame.sequence;
    }
    max_occluded = std::max(max_occluded, f.occluded_fraction);
    if (f.occluded_fraction >= 0.30) {
      ++occluded_frames;
      worst_occluded = std::min(worst_occluded, iou);
    }
    EXPECT_NE(r.state, SegmentationState::kLost) << "frame " << f.frame.sequence;
    EXPECT_GE(iou, 0.97) << "frame " << f.frame.sequence << ", arm hides "
                         << 100.0 * f.occluded_fraction << " %";
    EXPECT_LT(static_cast<double>(overlap(out, f.robot)),
              0.005 * static_cast<double>(std::max<std::size_t>(f.robot.count(), 1)))
        << "frame " << f.frame.sequence << ": robot pixels labelled object";
  }
  std::printf(
      "simulator: %zu frames, arm hides up to %.0f %% (%d frames >= 30 %%), worst IoU "
      "%.4f (frame %llu; %.4f over the frames >= 30 %%)\n",
      frames.size(), 100.0 * max_occluded, occluded_frames, worst,
      static_cast<unsigned long long>(worst_frame), worst_occluded);
  EXPECT_GE(occluded_frames, n / 2) << "the sweep must hide at least 30 % on most frames";
}

TEST(SegmenterOnSimulatorFrames, IouAbove097OnEveryFrameWithTheArmOccluding) {
  check_sequence(45, 0.35);  // 1.5 s, the arm hides 30–38 %
}

TEST(SegmenterOnSimulatorFrames, IouAbove097OverFiveSecondsOfAWiderSweep) {
  check_sequence(150, 0.5);  // 5 s: 2.5 breathing cycles, the arm hides up to 44 %
}

}  // namespace
}  // namespace imp::host
