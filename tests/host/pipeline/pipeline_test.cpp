// The host pipeline on simulator frames (tools/sim renders them with ground truth):
//  - with a ground-truth stand-in for the tracker (this test only): the plumbing — topology once,
//    a snapshot per frame, sequence numbers, the DCS growing with R, overlapped = synchronous;
//  - with the real FEM tracker: the patch surface stays within a few mm of the true sphere.
#include "host/pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <vector>

#include "host/mesh/object_mesh.hpp"
#include "host/pipeline/overlapped_pipeline.hpp"
#include "host/surface/vertex_normals.hpp"
#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::host {
namespace {

using Vec3 = Eigen::Vector3d;

struct Recorded {
  sim::Scenario scenario;
  std::vector<RgbdFrame> frames;
  std::vector<double> radius_m;  ///< true R per frame
  Vec3 centre;
};

/// Frames of `seconds` of the default scenario (breathing balloon 10–11 cm at 0.5 Hz, arm held
/// above the pole by gravity compensation, occluding part of the balloon).
const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded out;
    out.scenario = sim::Scenario{};
    const auto& c = out.scenario.object.center_base_m;
    out.centre = Vec3(c[0], c[1], c[2]);
    sim::Simulation simulation(out.scenario);
    const auto& g = out.scenario.physics.gravity_m_s2;
    auto hold = std::make_shared<sim::GravityCompensation>(
        sim::resolved_urdf_path(out.scenario.robot), Vec3(g[0], g[1], g[2]));
    auto gq = std::make_shared<std::vector<double>>(hold->joint_count());
    simulation.set_torque_source([hold, gq](const sim::World& w, std::span<double> tau) {
      hold->torques(w.joint_positions(), *gq);
      for (std::size_t j = 0; j < tau.size() && j < gq->size(); ++j) tau[j] += (*gq)[j];
    });
    struct Sink final : sim::FrameSink {
      Recorded* r = nullptr;
      void on_frame(const RgbdFrame& frame, const sim::FrameGroundTruth& truth) override {
        r->frames.push_back(frame);
        r->radius_m.push_back(truth.radius_m);
      }
    } sink;
    sink.r = &out;
    simulation.add_frame_sink(sink);
    simulation.run_until_ns(2'000'000'000);  // 2 s: 60 frames
    return out;
  }();
  return r;
}

/// Test-only stand-in for the FEM tracker: the object mesh's surface placed on the true sphere
/// of each frame (radially scaled rest shape; R looked up by the cloud's capture time, so it
/// works on either thread), every vertex visible.
class GroundTruthStage final : public TrackingStage {
 public:
  GroundTruthStage(const PipelineConfig& config, const Recorded& rec) : rec_(&rec) {
    mesh_ = build_object_mesh(config.object);
    pose_ = object_pose(config.object);
    surface_ = extract_surface(mesh_, {.exclude_fixed_base = true});
    triangles_.resize(surface_.triangles.size());
    for (std::size_t t = 0; t < triangles_.size(); ++t) {
      for (std::size_t k = 0; k < 3; ++k) {
        triangles_[t][k] = surface_.node_to_vertex[static_cast<std::size_t>(surface_.triangles[t][k])];
      }
    }
    const std::size_t n = surface_.vertex_count();
    frame_.positions_m.resize(n);
    frame_.normals.resize(n);
    frame_.visible.assign(n, 1);
  }
  const TrackedFrame& track(const PointCloud& cloud, const CameraModel&,
                            std::span<const std::uint16_t>) override {
    const double rest = 0.10;
    double radius_m = 0.10;
    for (std::size_t k = 0; k < rec_->frames.size(); ++k) {
      if (rec_->frames[k].capture_time_ns == cloud.capture_time_ns) radius_m = rec_->radius_m[k];
    }
    for (std::size_t v = 0; v < surface_.vertex_count(); ++v) {
      const Vec3& x = mesh_.nodes[static_cast<std::size_t>(surface_.vertex_nodes[v])];
      frame_.positions_m[v] = pose_ * (x * (radius_m / rest));
    }
    compute_vertex_normals(frame_.positions_m, triangles_, frame_.normals);
    frame_.capture_time_ns = cloud.capture_time_ns;
    frame_.status = first_ ? TrackStatus::kRegistered : TrackStatus::kTracked;
    frame_.visible_count = surface_.vertex_count();
    frame_.visible_fraction = 1.0;
    frame_.residual_rms_m = 0.0;
    first_ = false;
    return frame_;
  }
  [[nodiscard]] const SurfaceMesh& surface() const override { return surface_; }

 private:
  TetMesh mesh_;
  Eigen::Isometry3d pose_;
  SurfaceMesh surface_;
  std::vector<std::array<int, 3>> triangles_;
  TrackedFrame frame_;
  const Recorded* rec_;
  bool first_ = true;
};

/// Largest | |p − c| − R | over the patch vertices of a state [m].
double radial_error(const geo::PatchState& s, const Vec3& c, double r) {
  double worst = 0.0;
  for (std::uint32_t v = 0; v < s.vertex_count; ++v) {
    worst = std::max(worst, std::abs((s.position[v] - c).norm() - r));
  }
  return worst;
}

TEST(Pipeline, StandInTrackerGivesOneTopologyAndASnapshotPerFrame) {
  const Recorded& rec = recorded();
  ASSERT_GE(rec.frames.size(), 55U);
  PipelineConfig config;
  config.pipeline.session_id = 77;
  auto stage = std::make_unique<GroundTruthStage>(config, rec);
  std::int64_t clock = 0;
  Pipeline pipeline(config, std::move(stage), [&] { return clock; });
  std::size_t topologies = 0;
  std::uint64_t expected_sequence = 0;
  std::unique_ptr<geo::PatchTopology> scs;
  auto decoded = std::make_unique<geo::PatchState>();
  for (std::size_t k = 0; k < rec.frames.size(); ++k) {
    clock = rec.frames[k].capture_time_ns + 5'000'000;
    const PipelineOutput& out = pipeline.process(rec.frames[k]);
    ASSERT_TRUE(out.error.empty()) << "frame " << k << ": " << out.error;
    ASSERT_NE(out.snapshot, nullptr);
    if (out.topology != nullptr) {
      ++topologies;
      EXPECT_EQ(out.topology->session_id, 77U);
      scs = std::make_unique<geo::PatchTopology>(*out.topology);
    }
    ASSERT_NE(scs, nullptr);
    const auto& h = out.snapshot->header;
    EXPECT_EQ(h.session_id, 77U);
    EXPECT_EQ(h.sequence, expected_sequence++);
    EXPECT_EQ(h.capture_time_ns, rec.frames[k].capture_time_ns);
    EXPECT_EQ(h.publish_time_ns, clock);
    EXPECT_EQ(h.vertex_count, scs->vertex_count);  // constant cardinality
    EXPECT_FLOAT_EQ(h.visible_fraction, 1.0F);
    ASSERT_EQ(snapshot::decode(*out.snapshot, *decoded), snapshot::CodecStatus::kOk);
    EXPECT_LE(radial_error(*decoded, rec.centre, rec.radius_m[k]), 0.5e-3) << "frame " << k;
    // The DCS scales with the sphere's radius against the SCS of the first frame.
    const double scale = rec.radius_m[k] / rec.radius_m[0];
    double worst = 0.0;
    for (std::uint32_t v = 0; v < scs->vertex_count; ++v) {
      worst = std::max(worst, (out.state->uv_dcs[v] - scs->uv_scs[v] * scale).norm());
    }
    EXPECT_LE(worst, 1e-6) << "frame " << k;
    EXPECT_GT(out.times.segmentation_s, 0.0);
    EXPECT_GT(out.times.point_cloud_s, 0.0);
  }
  EXPECT_EQ(topologies, 1U);
  EXPECT_GE(scs->vertex_count, 7U);
  EXPECT_EQ(pipeline.counters().snapshots, rec.frames.size());
  EXPECT_EQ(pipeline.counters().sessions, 1U);
  EXPECT_EQ(pipeline.counters().rejected_frames, 0U);
  std::printf("patch: %u vertices, %u triangles\n", scs->vertex_count, scs->triangle_count);
}

TEST(Pipeline, RejectsAMalformedFrameAndCarriesOn) {
  const Recorded& rec = recorded();
  PipelineConfig config;
  auto stage = std::make_unique<GroundTruthStage>(config, rec);
  Pipeline pipeline(config, std::move(stage));
  RgbdFrame bad = rec.frames[0];
  bad.depth.resize(100);
  const PipelineOutput& out = pipeline.process(bad);
  EXPECT_EQ(out.snapshot, nullptr);
  EXPECT_NE(out.error.find("frame rejected"), std::string::npos) << out.error;
  EXPECT_EQ(pipeline.counters().rejected_frames, 1U);
  EXPECT_NE(pipeline.process(rec.frames[1]).snapshot, nullptr);
  pipeline.reset();
  const PipelineOutput& again = pipeline.process(rec.frames[2]);
  ASSERT_NE(again.topology, nullptr);
  EXPECT_EQ(again.topology->session_id, 2U);
  EXPECT_EQ(again.snapshot->header.sequence, 0U);
}

TEST(Pipeline, OverlappedModeGivesTheSameSnapshotsAsSynchronous) {
  const Recorded& rec = recorded();
  const std::size_t n = 20;
  PipelineConfig config;
  const auto bytes_of = [](const PipelineOutput& out) {
    std::vector<std::byte> b(proto::snapshot::wire_size(out.snapshot->header.vertex_count));
    EXPECT_EQ(snapshot::to_bytes(*out.snapshot, b), b.size());
    return b;
  };
  std::vector<std::vector<std::byte>> sync_bytes;
  {
    Pipeline pipeline(config, std::make_unique<GroundTruthStage>(config, rec),
                      [] { return std::int64_t{0}; });
    for (std::size_t k = 0; k < n; ++k) {
      const PipelineOutput& out = pipeline.process(rec.frames[k]);
      ASSERT_NE(out.snapshot, nullptr) << out.error;
      sync_bytes.push_back(bytes_of(out));
    }
  }
  Pipeline pipeline(config, std::make_unique<GroundTruthStage>(config, rec),
                    [] { return std::int64_t{0}; });
  std::vector<std::vector<std::byte>> overlapped_bytes;  // written by the back thread only
  std::size_t missing = 0;
  {
    OverlappedPipeline run(pipeline, [&](const PipelineOutput& out) {
      if (out.snapshot == nullptr) {
        ++missing;
        return;
      }
      overlapped_bytes.push_back(bytes_of(out));
    });
    for (std::size_t k = 0; k < n; ++k) ASSERT_TRUE(run.submit(rec.frames[k]));
    run.stop();
    EXPECT_FALSE(run.submit(rec.frames[0]));
    EXPECT_EQ(run.submitted(), n);
    EXPECT_EQ(run.dropped(), 0U);
  }
  EXPECT_EQ(missing, 0U);
  ASSERT_EQ(overlapped_bytes.size(), n);
  for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(overlapped_bytes[k], sync_bytes[k]) << "frame " << k;
  EXPECT_EQ(pipeline.counters().snapshots, n);
}

TEST(Pipeline, OverlappedModeWithDroppingKeepsTheNewestFrame) {
  const Recorded& rec = recorded();
  PipelineConfig config;
  Pipeline pipeline(config, std::make_unique<GroundTruthStage>(config, rec));
  std::vector<std::uint64_t> seen;
  {
    OverlappedPipeline run(pipeline, [&](const PipelineOutput& out) {
      seen.push_back(out.frame_sequence);
    }, /*drop_when_busy=*/true);
    for (std::size_t k = 0; k < 30; ++k) ASSERT_TRUE(run.submit(rec.frames[k]));
    run.stop();
    EXPECT_EQ(run.submitted() , 30U);
    EXPECT_EQ(seen.size() + run.dropped(), 30U);
  }
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), rec.frames[29].sequence);  // the last frame is never dropped
  for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_GT(seen[k], seen[k - 1]);
}

TEST(Pipeline, FemTrackerKeepsThePatchWithinAFewMillimetresOfTheTrueSphere) {
  const Recorded& rec = recorded();
  PipelineConfig config;
  Pipeline pipeline(config);
  double worst = 0.0;
  double worst_dcs = 0.0;
  double sum2 = 0.0;
  std::size_t count = 0;
  std::size_t snapshots = 0;
  for (std::size_t k = 0; k < rec.frames.size(); ++k) {
    const PipelineOutput& out = pipeline.process(rec.frames[k]);
    if (out.snapshot == nullptr) continue;
    ++snapshots;
    if (rec.frames[k].capture_time_ns < 1'000'000'000) continue;  // after the first second
    const double e = radial_error(*out.state, rec.centre, rec.radius_m[k]);
    worst = std::max(worst, e);
    // The DCS against the exact log map of the true sphere at the tracked seed (both points
    // projected onto the sphere), in the frame of the DCS seed axis: the DEM on a tracked mesh.
    const Vec3 d0 = (out.state->position[0] - rec.centre).normalized();
    const Vec3 axis = pipeline.patch()->seed_axis();
    const Vec3 e1 = (axis - d0 * d0.dot(axis)).normalized();
    const Vec3 e2 = d0.cross(e1);
    for (std::uint32_t v = 1; v < out.state->vertex_count; ++v) {
      const Vec3 d = (out.state->position[v] - rec.centre).normalized();
      const double theta = std::acos(std::clamp(d.dot(d0), -1.0, 1.0));
      const Vec3 t = (d - d0 * d.dot(d0)).normalized();
      const Eigen::Vector2d exact = rec.radius_m[k] * theta * Eigen::Vector2d(t.dot(e1), t.dot(e2));
      worst_dcs = std::max(worst_dcs, (out.state->uv_dcs[v] - exact).norm());
    }
    for (std::uint32_t v = 0; v < out.state->vertex_count; ++v) {
      const double d = (out.state->position[v] - rec.centre).norm() - rec.radius_m[k];
      sum2 += d * d;
      ++count;
    }
  }
  ASSERT_GT(count, 0U);
  const double rms = std::sqrt(sum2 / static_cast<double>(count));
  std::printf("FEM pipeline: %zu snapshots of %zu frames; patch radial error after 1 s: "
              "RMS %.2f mm, max %.2f mm; DCS vs the true sphere's log map: max %.2f mm\n", snapshots,
              rec.frames.size(), rms * 1e3, worst * 1e3, worst_dcs * 1e3);
  EXPECT_GE(snapshots, rec.frames.size() - 2);
  EXPECT_LE(worst, 3e-3);
  EXPECT_LE(worst_dcs, 3e-3);
}

}  // namespace
}  // namespace imp::host
