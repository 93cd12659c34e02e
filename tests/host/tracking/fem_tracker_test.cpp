// The FEM tracker on a synthetic inflating hemisphere (R from 10 to 11 cm at 0.5 Hz, depth noise
// σ = 0.5 mm, a cylinder occluding part of it), against the exact sphere.
#include "host/tracking/fem_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "host/mesh/hemisphere_mesher.hpp"
#include "host/pipeline/pipeline_config.hpp"
#include "synthetic_balloon.hpp"

namespace imp::host {
namespace {

using testing::BalloonScene;
using testing::make_frame;

TetMesh balloon_mesh(double edge_m = 0.022) {
  HemisphereSpec spec;
  spec.radius_m = 0.10;
  spec.edge_length_m = edge_m;
  return mesh_solid_hemisphere(spec);
}

Eigen::Isometry3d pose_at(const Eigen::Vector3d& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = p;
  return t;
}

struct SequenceStats {
  double worst_visible_rms_m = 0.0;  ///< per frame RMS over visible vertices, worst frame
  double worst_visible_max_m = 0.0;
  double worst_occluded_max_m = 0.0;
  double worst_occluded_roughness_m = 0.0;  ///< |e_i − mean of neighbours' e|, occluded vertices
  double mean_occluded_fraction = 0.0;      ///< of the free surface vertices
  double worst_base_motion_m = 0.0;
  double registration_error_m = 0.0;
  double worst_residual_m = 0.0;
  double mean_visible_error_m = 0.0;  ///< signed radial error, visible patch vertices, all frames
  std::size_t frames_checked = 0;
  std::size_t bad_status = 0;
  std::size_t outliers_rejected = 0;
};

SequenceStats run_sequence(const BalloonScene& scene, const FemTrackerConfig& cfg, int frames,
                           int settle_frames, bool with_depth, double patch_angle_rad = 0.8,
                           double edge_m = 0.022) {
  const TetMesh mesh = balloon_mesh(edge_m);
  FemTracker tracker(mesh, pose_at(scene.centre_m), cfg);
  const SurfaceMesh& surface = tracker.surface();
  // Vertex neighbours on the surface, for the roughness measure.
  std::vector<std::vector<int>> nbr(surface.vertex_count());
  for (const auto& t : surface.triangles) {
    for (int a = 0; a < 3; ++a) {
      const int i =
          surface.node_to_vertex[static_cast<std::size_t>(t[static_cast<std::size_t>(a)])];
      const int j =
          surface
              .node_to_vertex[static_cast<std::size_t>(t[static_cast<std::size_t>((a + 1) % 3)])];
      nbr[static_cast<std::size_t>(i)].push_back(j);
      nbr[static_cast<std::size_t>(j)].push_back(i);
    }
  }
  std::mt19937 rng(7);
  const CameraModel camera = scene.camera();
  SequenceStats st;
  std::vector<double> err(surface.vertex_count());
  double visible_error_sum = 0.0;
  std::size_t visible_error_count = 0;
  for (int k = 0; k < frames; ++k) {
    const double t = k / 30.0;
    const auto f = make_frame(scene, t, with_depth, rng);
    const TrackedFrame& out = tracker.track(f.cloud, camera, f.depth);
    // The base nodes stay at the registered rest pose, grown by the rest scale.
    for (std::size_t i = 0; i < mesh.node_count(); ++i) {
      if (mesh.fixed[i] == 0) continue;
      st.worst_base_motion_m = std::max(
          st.worst_base_motion_m,
          (tracker.node_positions()[i] - tracker.T_base_mesh() * (out.rest_scale * mesh.nodes[i]))
              .norm());
    }
    if (k == 0)
      st.registration_error_m = (tracker.T_base_mesh().translation() - scene.centre_m).norm();
    if (k < settle_frames) continue;
    ++st.frames_checked;
    if (out.status != TrackStatus::kTracked) ++st.bad_status;
    st.outliers_rejected += out.outliers_rejected;
    st.worst_residual_m = std::max(st.worst_residual_m, out.residual_rms_m);
    double sum2 = 0.0;
    std::size_t nv = 0, nfree = 0, nocc = 0;
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      err[s] = scene.radial_error(t, out.positions_m[s]);
    }
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      if (mesh.fixed[static_cast<std::size_t>(surface.vertex_nodes[s])] != 0) continue;
      const Eigen::Vector3d dir = (out.positions_m[s] - scene.centre_m).normalized();
      if (dir.z() < std::cos(patch_angle_rad)) continue;
      ++nfree;
      if (out.visible[s] != 0) {
        visible_error_sum += err[s];
        ++visible_error_count;
        sum2 += err[s] * err[s];
        ++nv;
        st.worst_visible_max_m = std::max(st.worst_visible_max_m, std::abs(err[s]));
        if (std::getenv("IMP_TRACK_DEBUG") != nullptr && std::abs(err[s]) > 1e-3) {
          const Eigen::Vector3d to_cam =
              (camera.T_base_camera.translation() - out.positions_m[s]).normalized();
          std::printf(
              "  bad visible vertex %zu err %.2f mm dir (%.2f %.2f %.2f) normal.view %.2f\n", s,
              1e3 * err[s], dir.x(), dir.y(), dir.z(), out.normals[s].dot(to_cam));
        }
      } else {
        ++nocc;
        if (std::getenv("IMP_TRACK_DEBUG") != nullptr && std::abs(err[s]) > 3e-3) {
          const Eigen::Vector3d to_cam =
              (camera.T_base_camera.translation() - out.positions_m[s]).normalized();
          std::printf(
              "  bad occluded vertex %zu err %.2f mm dir (%.2f %.2f %.2f) normal.view %.2f\n", s,
              1e3 * err[s], dir.x(), dir.y(), dir.z(), out.normals[s].dot(to_cam));
        }
        st.worst_occluded_max_m = std::max(st.worst_occluded_max_m, std::abs(err[s]));
        double mean = 0.0;
        for (int j : nbr[s])
          mean += err[static_cast<std::size_t>(j)];
        mean /= static_cast<double>(std::max<std::size_t>(1, nbr[s].size()));
        st.worst_occluded_roughness_m =
            std::max(st.worst_occluded_roughness_m, std::abs(err[s] - mean));
      }
    }
    st.mean_occluded_fraction += static_cast<double>(nocc) / static_cast<double>(nfree);
    if (std::getenv("IMP_TRACK_DEBUG") != nullptr) {
      double mean = 0.0;
      for (std::size_t q = 0; q < surface.vertex_count(); ++q)
        if (out.visible[q]) mean += err[q];
      std::printf(
          "occ=%.2f nfree=%zu t=%.3f R=%.4f vis=%zu rms=%.3f mean=%.3f resid=%.3f it=%d cg=%d "
          "corr=%zu out=%zu s=%.5f T=%.3fms\n",
          f.occluded_fraction, nfree, t, f.radius_m, nv,
          1e3 * std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(nv, 1))),
          1e3 * mean / static_cast<double>(std::max<std::size_t>(nv, 1)), 1e3 * out.residual_rms_m,
          out.iterations, out.cg_iterations, out.correspondences, out.outliers_rejected,
          out.rest_scale, 1e3 * out.time_s);
    }
    if (nv > 0)
      st.worst_visible_rms_m =
          std::max(st.worst_visible_rms_m, std::sqrt(sum2 / static_cast<double>(nv)));
  }
  st.mean_occluded_fraction /= static_cast<double>(std::max<std::size_t>(1, st.frames_checked));
  st.mean_visible_error_m =
      visible_error_sum / static_cast<double>(std::max<std::size_t>(1, visible_error_count));
  return st;
}

void print(const char* name, const SequenceStats& s) {
  std::printf(
      "%s: %zu frames, visible RMS ≤ %.3f mm, visible max %.3f mm, occluded max %.3f mm, "
      "occluded roughness %.3f mm, occluded %.0f %% of the vertices, residual ≤ %.3f mm, "
      "base moved %.2g m, registration off by %.3f mm, %zu outliers rejected, %zu frames not "
      "'tracked'\n",
      name, s.frames_checked, 1e3 * s.worst_visible_rms_m, 1e3 * s.worst_visible_max_m,
      1e3 * s.worst_occluded_max_m, 1e3 * s.worst_occluded_roughness_m,
      100.0 * s.mean_occluded_fraction, 1e3 * s.worst_residual_m, s.worst_base_motion_m,
      1e3 * s.registration_error_m, s.outliers_rejected, s.bad_status);
}

TEST(FemTracker, FollowsAnInflatingHemisphereUnderOcclusion) {
  const BalloonScene scene;
  const SequenceStats s = run_sequence(scene, FemTrackerConfig{}, 60, 15, true);
  print("occluder, depth image", s);
  EXPECT_LT(s.worst_visible_rms_m, 0.5e-3);
  EXPECT_LT(s.worst_visible_max_m, 1.0e-3);
  EXPECT_GT(s.mean_occluded_fraction, 0.3);
  EXPECT_LT(s.worst_occluded_max_m, 1.0e-3);
  EXPECT_LT(s.worst_occluded_roughness_m, 0.5e-3);
  EXPECT_LT(s.registration_error_m, 0.5e-3);
  EXPECT_EQ(s.worst_base_motion_m, 0.0);
  EXPECT_EQ(s.bad_status, 0u);
}

TEST(FemTracker, FollowsWithVisibilityFromTheCloudAlone) {
  const BalloonScene scene;
  const SequenceStats s = run_sequence(scene, FemTrackerConfig{}, 45, 15, false);
  print("occluder, no depth image", s);
  EXPECT_LT(s.worst_visible_rms_m, 0.5e-3);
  EXPECT_LT(s.worst_visible_max_m, 1.0e-3);
  EXPECT_GT(s.mean_occluded_fraction, 0.3);
  EXPECT_LT(s.worst_occluded_max_m, 1.0e-3);
  EXPECT_EQ(s.bad_status, 0u);
}

TEST(FemTracker, RejectsOutlierPoints) {
  BalloonScene scene;
  scene.outlier_fraction = 0.10;
  const SequenceStats s = run_sequence(scene, FemTrackerConfig{}, 45, 15, false);
  print("10 % outliers", s);
  EXPECT_GT(s.outliers_rejected, 30u * 50u);  // most of the ~250 outliers per frame
  EXPECT_LT(s.worst_visible_rms_m, 0.5e-3);
  EXPECT_LT(s.worst_visible_max_m, 1.0e-3);
  EXPECT_LT(s.worst_occluded_max_m, 1.0e-3);
}

// Without the growth prior the solid resists inflation: the visible part still follows the data
// (a little less closely), occluded vertices lag behind but stay bounded and smooth, and the
// base stays exactly where the registration put it.
TEST(FemTracker, WithoutTheGrowthPriorOccludedVerticesStayBoundedAndSmooth) {
  const BalloonScene scene;
  FemTrackerConfig cfg;
  cfg.adapt_rest_scale = false;
  const SequenceStats s = run_sequence(scene, cfg, 45, 15, false);
  print("no growth prior", s);
  EXPECT_LT(s.worst_visible_rms_m, 1.0e-3);
  EXPECT_LT(s.worst_occluded_max_m, 1.5 * (scene.r_max_m - scene.r_min_m));
  EXPECT_LT(s.worst_occluded_roughness_m, 3.0e-3);
  EXPECT_EQ(s.worst_base_motion_m, 0.0);
}

// Read against the tangent plane, a vertex's points on a convex surface lie below it by their
// sag t²/2R, so the tracked dome sinks into the balloon; read against the rest shape's curvature
// the bias goes. A still balloon (R = 10 cm, the rest size) with depth noise, no occluder, on
// the 1.5 cm mesh of the dry run.
TEST(FemTracker, CurvatureCorrectionRemovesTheInwardBiasOfTheVisibleDome) {
  BalloonScene scene;
  scene.r_max_m = scene.r_min_m;
  scene.occluder = false;
  FemTrackerConfig plane;
  plane.curvature_correction = false;
  FemTrackerConfig curved;
  curved.curvature_correction = true;
  const SequenceStats p = run_sequence(scene, plane, 30, 10, false, 0.8, 0.015);
  const SequenceStats c = run_sequence(scene, curved, 30, 10, false, 0.8, 0.015);
  std::printf("mean visible radial error: tangent plane %+.4f mm, curvature %+.4f mm\n",
              1e3 * p.mean_visible_error_m, 1e3 * c.mean_visible_error_m);
  EXPECT_LT(p.mean_visible_error_m, -0.03e-3);  // the bias being removed is there
  EXPECT_LT(std::abs(c.mean_visible_error_m), 0.5 * std::abs(p.mean_visible_error_m));
  EXPECT_LT(c.worst_visible_rms_m, 0.5e-3);
}

TEST(FemTracker, RigidPreRegistrationRecoversAnOffsetPose) {
  BalloonScene scene;
  scene.r_max_m = scene.r_min_m;  // still
  scene.occluder = false;
  const TetMesh mesh = balloon_mesh();
  const Eigen::Isometry3d guess = pose_at(scene.centre_m + Eigen::Vector3d(0.008, -0.006, 0.005));
  FemTracker tracker(mesh, guess, FemTrackerConfig{});
  std::mt19937 rng(3);
  const auto f = make_frame(scene, 0.0, false, rng);
  const TrackedFrame& out = tracker.track(f.cloud, scene.camera());
  EXPECT_EQ(out.status, TrackStatus::kRegistered);
  EXPECT_LT((tracker.T_base_mesh().translation() - scene.centre_m).norm(), 0.5e-3);
  for (int k = 1; k < 5; ++k) {
    (void)tracker.track(make_frame(scene, k / 30.0, false, rng).cloud, scene.camera());
  }
  EXPECT_EQ(tracker.last().status, TrackStatus::kTracked);
  double worst = 0.0;
  for (std::size_t s = 0; s < tracker.surface().vertex_count(); ++s) {
    if (tracker.last().visible[s] == 0) continue;
    worst = std::max(
        worst, std::abs((tracker.last().positions_m[s] - scene.centre_m).norm() - scene.r_min_m));
  }
  EXPECT_LT(worst, 1e-3);
}

// With rotation on, the fit of a tilted guess must at least keep the dome on the data.
TEST(FemTracker, RotationalPreRegistrationKeepsTheDomeOnTheData) {
  BalloonScene scene;
  scene.r_max_m = scene.r_min_m;
  scene.occluder = false;
  Eigen::Isometry3d guess = pose_at(scene.centre_m + Eigen::Vector3d(0.004, 0.003, -0.003));
  guess.linear() =
      Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  FemTrackerConfig cfg;
  cfg.register_rotation = true;
  FemTracker tracker(balloon_mesh(), guess, cfg);
  std::mt19937 rng(5);
  const TrackedFrame& out = tracker.track(make_frame(scene, 0.0, false, rng).cloud, scene.camera());
  EXPECT_EQ(out.status, TrackStatus::kRegistered);
  // The sphere centre (mesh origin) is observable whatever the rotation.
  EXPECT_LT((tracker.T_base_mesh().translation() - scene.centre_m).norm(), 1e-3);
  EXPECT_LT(out.residual_rms_m, 0.5e-3);
}

// The helper threads of the FEM loops (FemTrackerConfig::threads) change when, not what: every
// node of every frame is bit-identical to the tracker's on its own thread.
TEST(FemTracker, HelperThreadsDoNotChangeTheResultByOneBit) {
  const BalloonScene scene;
  const TetMesh mesh = balloon_mesh();  // 2048 tets: 16 chunks per element loop
  FemTrackerConfig one;
  one.threads = 1;
  FemTrackerConfig three = one;
  three.threads = 3;
  FemTracker alone(mesh, pose_at(scene.centre_m), one);
  FemTracker shared(mesh, pose_at(scene.centre_m), three);
  std::mt19937 rng(11);
  for (int k = 0; k < 8; ++k) {
    const auto f = make_frame(scene, k / 30.0, true, rng);
    const TrackedFrame& a = alone.track(f.cloud, scene.camera(), f.depth);
    const TrackedFrame& b = shared.track(f.cloud, scene.camera(), f.depth);
    ASSERT_EQ(b.status, a.status) << "frame " << k;
    if (k > 0) {
      ASSERT_EQ(a.status, TrackStatus::kTracked) << "frame " << k;
    }
    EXPECT_EQ(b.cg_iterations, a.cg_iterations) << "frame " << k;
    const auto na = alone.node_positions();
    const auto nb = shared.node_positions();
    ASSERT_EQ(na.size(), nb.size());
    ASSERT_EQ(0, std::memcmp(na.data(), nb.data(), na.size() * sizeof(na[0]))) << "frame " << k;
  }
  EXPECT_THROW(FemTracker(mesh, pose_at(scene.centre_m),
                          [] {
                            FemTrackerConfig c;
                            c.threads = 0;
                            return c;
                          }()),
               std::invalid_argument);
}

class FemTrackerInput : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_.occluder = false;
    for (int k = 0; k < 3; ++k)
      (void)tracker_.track(frame(k).cloud, scene_.camera());
    ASSERT_EQ(tracker_.last().status, TrackStatus::kTracked);
    before_.assign(tracker_.node_positions().begin(), tracker_.node_positions().end());
  }
  testing::SyntheticFrame frame(int k) { return make_frame(scene_, k / 30.0, false, rng_); }
  [[nodiscard]] bool state_unchanged() const {
    for (std::size_t i = 0; i < before_.size(); ++i) {
      if (tracker_.node_positions()[i] != before_[i]) return false;
    }
    return true;
  }
  [[nodiscard]] bool all_finite() const {
    for (const auto& p : tracker_.node_positions()) {
      if (!p.allFinite()) return false;
    }
    return true;
  }
  BalloonScene scene_;
  std::mt19937 rng_{11};
  FemTracker tracker_{balloon_mesh(), pose_at(scene_.centre_m), FemTrackerConfig{}};
  std::vector<Eigen::Vector3d> before_;
};

TEST_F(FemTrackerInput, EmptyCloudKeepsTheElasticPrediction) {
  const PointCloud empty;
  for (int k = 0; k < 3; ++k) {
    const TrackedFrame& out = tracker_.track(empty, scene_.camera());
    EXPECT_EQ(out.status, TrackStatus::kNoData);
    EXPECT_EQ(out.visible_count, 0u);
  }
  EXPECT_TRUE(all_finite());
  double worst = 0.0;
  for (std::size_t i = 0; i < before_.size(); ++i) {
    worst = std::max(worst, (tracker_.node_positions()[i] - before_[i]).norm());
  }
  EXPECT_LT(worst, 2e-3);  // no data: the mesh coasts and settles, it does not jump
}

TEST_F(FemTrackerInput, NonFinitePointsAreSkippedAndCounted) {
  auto f = frame(3);
  PointCloud dirty = f.cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < 40; ++i) {
    dirty.points.push_back({nan, 0.1f, 0.2f});
    dirty.points.push_back({0.2f, inf, 0.2f});
    dirty.weights.push_back(1.0f);
    dirty.weights.push_back(1.0f);
  }
  dirty.weights[0] = -1.0f;  // a negative weight is invalid too
  dirty.weights[1] = nan;
  const TrackedFrame& out = tracker_.track(dirty, scene_.camera());
  EXPECT_EQ(out.status, TrackStatus::kTracked);
  EXPECT_EQ(out.points_invalid, 82u);
  EXPECT_EQ(out.points_used, f.cloud.size() - 2);
  EXPECT_TRUE(all_finite());
  EXPECT_LT(out.residual_rms_m, 0.5e-3);
}

TEST_F(FemTrackerInput, MismatchedArraysAndBadCamerasAreRejectedWithoutChangingTheState) {
  auto f = frame(3);
  PointCloud short_weights = f.cloud;
  short_weights.weights.pop_back();
  EXPECT_EQ(tracker_.track(short_weights, scene_.camera()).status, TrackStatus::kBadInput);
  CameraModel bad = scene_.camera();
  bad.intrinsics.fx = 0.0;
  EXPECT_EQ(tracker_.track(f.cloud, bad).status, TrackStatus::kBadInput);
  bad = scene_.camera();
  bad.T_base_camera.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tracker_.track(f.cloud, bad).status, TrackStatus::kBadInput);
  const std::vector<std::uint16_t> small_depth(100, 500);
  EXPECT_EQ(tracker_.track(f.cloud, scene_.camera(), small_depth).status, TrackStatus::kBadInput);
  EXPECT_TRUE(state_unchanged());
  EXPECT_EQ(tracker_.track(f.cloud, scene_.camera()).status, TrackStatus::kTracked);
}

TEST_F(FemTrackerInput, LosesTheTrackOnForeignDataAndReRegistersWhenTheObjectReturns) {
  const int frames_to_lose = tracker_.config().lost_after_frames;
  TrackStatus last = TrackStatus::kTracked;
  for (int k = 0; k < frames_to_lose; ++k) {
    PointCloud elsewhere = frame(3 + k).cloud;
    for (auto& p : elsewhere.points)
      p += Eigen::Vector3f(0.0f, 0.0f, 0.3f);  // 30 cm away
    last = tracker_.track(elsewhere, scene_.camera()).status;
  }
  EXPECT_EQ(last, TrackStatus::kLost);
  EXPECT_TRUE(all_finite());
  EXPECT_EQ(tracker_.track(frame(10).cloud, scene_.camera()).status, TrackStatus::kRegistered);
  EXPECT_EQ(tracker_.track(frame(11).cloud, scene_.camera()).status, TrackStatus::kTracked);
  EXPECT_LT(tracker_.last().residual_rms_m, 0.5e-3);
}

TEST(FemTrackerConfig, ReadsTomlAndReportsBadKeys) {
  FemTrackerConfig c;
  config::load_string("young_modulus = 5000.0\npoisson_ratio = 0.4\niterations = 3\n", "t.toml",
                      [&](config::Section& s) { bind(s, c); });
  EXPECT_EQ(c.young_modulus_pa, 5000.0);
  EXPECT_EQ(c.poisson_ratio, 0.4);
  EXPECT_EQ(c.iterations, 3);
  const auto message = [](const char* text) {
    FemTrackerConfig d;
    try {
      config::load_string(text, "t.toml", [&](config::Section& s) { bind(s, d); });
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("poisson_ratio = 0.5\n").find("poisson_ratio"), std::string::npos);
  EXPECT_NE(message("young_modulus = -1.0\n").find("young_modulus"), std::string::npos);
  EXPECT_NE(message("youngs_modulus = 3000.0\n").find("youngs_modulus"), std::string::npos);
  EXPECT_NE(message("min_gate = 0.5\nmax_correspondence = 0.1\n").find("min_gate"),
            std::string::npos);
  EXPECT_THROW(FemTracker(balloon_mesh(), Eigen::Isometry3d::Identity(),
                          FemTrackerConfig{.time_step_s = 0.0}),
               std::invalid_argument);
}

/// The dry run's pipeline file (tools/dryrun/pipeline.toml), so that the case below follows the
/// shipped [tracker] and [object] settings.
host::PipelineConfig dry_run_pipeline() {
  const char* src = std::getenv("IMP_SOURCE_DIR");
  return load_pipeline_config(std::string(src != nullptr ? src : ".") +
                              "/tools/dryrun/pipeline.toml");
}

// A deformation the growth prior cannot explain: on top of the breathing the dome is squeezed
// into an ellipsoid (semi-axes R·(1 ± 4 %) along x and y at 0.5 Hz, ±4 mm at R = 10 cm). The
// dry run's mesh is stiffer than the default, to average the depth noise over more vertices;
// where the camera sees the surface it must still follow the squeeze. A mesh ten times stiffer
// again fails the same bound, so the case tells a regulariser from one that imposes the prior's
// shape. (Occluded vertices cannot follow a squeeze they have no data on, at any stiffness.)
TEST(FemTracker, TheDryRunsStiffnessStillFollowsANonUniformSqueeze) {
  BalloonScene scene;
  scene.squeeze = 0.04;
  const PipelineConfig d = dry_run_pipeline();
  FemTrackerConfig too_stiff = d.tracker;
  too_stiff.young_modulus_pa *= 10.0;
  const double edge_m = d.object.edge_length_m;
  const SequenceStats s = run_sequence(scene, d.tracker, 60, 15, true, 0.8, edge_m);
  const SequenceStats t = run_sequence(scene, too_stiff, 60, 15, true, 0.8, edge_m);
  std::printf("E = %.0f Pa (tools/dryrun/pipeline.toml), ", d.tracker.young_modulus_pa);
  print("squeezed", s);
  std::printf("E = %.0f Pa, ", too_stiff.young_modulus_pa);
  print("squeezed", t);
  EXPECT_LT(s.worst_visible_rms_m, 0.5e-3);
  EXPECT_LT(s.worst_visible_max_m, 1.0e-3);
  EXPECT_GT(t.worst_visible_rms_m, 0.5e-3) << "the squeeze no longer tells a too stiff mesh";
  EXPECT_EQ(s.bad_status, 0u);
}

}  // namespace
}  // namespace imp::host
