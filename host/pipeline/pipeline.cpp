#include "host/pipeline/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <stdexcept>
#include <utility>

#include "host/mesh/object_mesh.hpp"

namespace imp::host {

namespace {

using SteadyClock = std::chrono::steady_clock;

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double seconds_since(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

std::uint64_t initial_session_id(std::int64_t configured) {
  if (configured > 0) return static_cast<std::uint64_t>(configured);
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

bool fitted(TrackStatus s) { return s == TrackStatus::kTracked || s == TrackStatus::kRegistered; }

}  // namespace

std::unique_ptr<TrackingStage> make_fem_tracking_stage(const PipelineConfig& config) {
  return std::make_unique<FemTrackingStage>(build_object_mesh(config.object),
                                            object_pose(config.object), config.tracker);
}

Pipeline::Pipeline(const PipelineConfig& config, Clock clock)
    : Pipeline(config, make_fem_tracking_stage(config), std::move(clock)) {}

Pipeline::Pipeline(const PipelineConfig& config, std::unique_ptr<TrackingStage> tracker,
                   Clock clock)
    : config_(config),
      tracker_(std::move(tracker)),
      segmenter_(config.segmentation),
      cloud_builder_(config.point_cloud),
      snapshot_builder_(initial_session_id(config.pipeline.session_id), std::move(clock)),
      state_(std::make_unique<geo::PatchState>()),
      snapshot_(std::make_unique<proto::snapshot::Snapshot>()),
      session_id_(snapshot_builder_.session_id()) {
  if (!tracker_) throw std::invalid_argument("pipeline: no tracking stage");
}

Pipeline::~Pipeline() = default;

void Pipeline::reset() {
  ++session_id_;
  snapshot_builder_.start_session(session_id_);
  segmenter_.reset();
  if (auto* fem = dynamic_cast<FemTrackingStage*>(tracker_.get())) {
    fem->tracker().reset(object_pose(config_.object));
  }
  patch_.reset();
}

void Pipeline::front(const RgbdFrame& frame, FrontResult& out) {
  ++counters_.frames;
  out.frame_sequence = frame.sequence;
  out.capture_time_ns = frame.capture_time_ns;
  out.camera = frame.camera;
  out.times = {};
  out.ok = false;
  out.error.clear();
  const double cpu0 = thread_cpu_s();
  try {
    const auto pixels = static_cast<std::size_t>(frame.width()) *
                        static_cast<std::size_t>(frame.height());
    if (frame.width() <= 0 || frame.height() <= 0 || frame.depth.size() != pixels ||
        frame.bgr.size() != 3 * pixels) {
      throw std::invalid_argument(
          "frame " + std::to_string(frame.sequence) + ": " + std::to_string(frame.width()) + "x" +
          std::to_string(frame.height()) + " image with " + std::to_string(frame.depth.size()) +
          " depth and " + std::to_string(frame.bgr.size()) + " colour values");
    }
    auto t0 = SteadyClock::now();
    out.segmentation = segmenter_.segment(frame, out.mask);
    out.times.segmentation_s = seconds_since(t0);
    if (out.segmentation.state == SegmentationState::kLost) ++counters_.segmentation_lost;
    t0 = SteadyClock::now();
    out.cloud_stats = cloud_builder_.build(frame, out.mask, out.cloud);
    if (out.cloud_stats.tool_cleared) ++counters_.frames_with_tool;
    counters_.points_near_tool += out.cloud_stats.near_tool;
    out.times.point_cloud_s = seconds_since(t0);
    out.depth.assign(frame.depth.begin(), frame.depth.end());
    out.ok = true;
  } catch (const std::exception& e) {
    ++counters_.rejected_frames;
    out.error = e.what();
  }
  out.times.front_cpu_s = thread_cpu_s() - cpu0;
}

const PipelineOutput& Pipeline::back(const FrontResult& in) {
  const double cpu0 = thread_cpu_s();
  PipelineOutput& o = back_stages(in);
  o.times.back_cpu_s = thread_cpu_s() - cpu0;
  return o;
}

const std::vector<std::array<int, 3>>& Pipeline::surface_triangles() {
  const SurfaceMesh& surface = tracker_->surface();
  if (selection_mesh_.triangles.size() != surface.triangles.size()) {
    // Re-indexed from mesh nodes to surface vertices, as the tracker's per-vertex arrays are.
    selection_mesh_.triangles.resize(surface.triangles.size());
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      for (std::size_t c = 0; c < 3; ++c) {
        selection_mesh_.triangles[t][c] =
            surface.node_to_vertex[static_cast<std::size_t>(surface.triangles[t][c])];
      }
    }
  }
  return selection_mesh_.triangles;
}

std::span<const Eigen::Vector3d> Pipeline::patch_normals(const TrackedFrame& tf) {
  if (config_.patch.normal_rings <= 0 || tf.positions_m.empty() ||
      tf.positions_m.size() != tf.normals.size()) {
    return tf.normals;
  }
  if (!normal_fitter_ || normal_fitter_->vertex_count() != tf.positions_m.size()) {
    normal_fitter_ = std::make_unique<FittedNormals>(tf.positions_m.size(), surface_triangles(),
                                                     config_.patch.normal_rings);
  }
  if (patch_ && patch_->surface_vertex_count() == tf.positions_m.size()) {
    // Only the patch's vertices reach the snapshot (and its DEM).
    fitted_normals_ = tf.normals;
    (void)normal_fitter_->compute(tf.positions_m, tf.normals, fitted_normals_,
                                  patch_->surface_vertex());
  } else {
    fitted_normals_.resize(tf.positions_m.size());
    (void)normal_fitter_->compute(tf.positions_m, tf.normals, fitted_normals_);
  }
  return fitted_normals_;
}

PipelineOutput& Pipeline::back_stages(const FrontResult& in) {
  PipelineOutput& o = output_;
  o.frame_sequence = in.frame_sequence;
  o.capture_time_ns = in.capture_time_ns;
  o.segmentation = in.segmentation;
  o.tracking = TrackStatus::kNoData;
  o.patch = {};
  o.codec = snapshot::CodecStatus::kOk;
  o.topology = nullptr;
  o.state = nullptr;
  o.snapshot = nullptr;
  o.tracked = nullptr;
  o.quality = {};
  o.times = in.times;
  o.error.clear();
  if (!in.ok) {
    o.error = "frame rejected: " + in.error;
    return o;
  }

  auto t0 = SteadyClock::now();
  const TrackedFrame& tf = tracker_->track(in.cloud, in.camera, in.depth);
  o.times.tracking_s = seconds_since(t0);
  o.tracked = &tf;
  o.tracking = tf.status;
  if (tf.status == TrackStatus::kNoData) ++counters_.tracking_no_data;
  if (tf.status == TrackStatus::kLost || tf.status == TrackStatus::kBadInput) {
    ++counters_.tracking_lost;
    o.error = std::string("tracking: ") + std::string(to_string(tf.status));
    return o;
  }

  t0 = SteadyClock::now();
  const std::span<const Eigen::Vector3d> normals = patch_normals(tf);
  if (!patch_) {
    if (!fitted(tf.status)) {
      o.error = "waiting for the first fitted frame to select the patch";
      return o;
    }
    // Selection on this frame's surface.
    (void)surface_triangles();
    selection_mesh_.vertices = tf.positions_m;
    try {
      patch_ = std::make_unique<SurfacePatch>(selection_mesh_, normals, config_.patch,
                                              session_id_);
    } catch (const std::exception& e) {
      ++counters_.selection_failed;
      o.times.patch_s = seconds_since(t0);
      o.error = e.what();
      return o;
    }
    ++counters_.sessions;
    o.topology = &patch_->topology();
  }
  o.patch = patch_->update(tf.positions_m, normals, *state_);
  o.times.patch_s = seconds_since(t0);
  if (!o.patch.ok()) {
    ++counters_.patch_failed;
    o.error = std::string("patch: ") + std::string(to_string(o.patch.status)) + " (element " +
              std::to_string(o.patch.element) + ")";
    return o;
  }
  o.state = state_.get();
  o.quality.visible_fraction = patch_->visible_fraction(tf.visible);
  o.quality.residual_m = std::isfinite(tf.residual_rms_m) && tf.residual_rms_m >= 0.0
                             ? tf.residual_rms_m
                             : 0.0;
  if (tf.status == TrackStatus::kNoData && !config_.pipeline.publish_without_data) {
    o.error = "no data this frame (publish_without_data = false)";
    return o;
  }

  t0 = SteadyClock::now();
  o.codec = snapshot_builder_.build(*state_, in.capture_time_ns, o.quality, *snapshot_);
  o.times.snapshot_s = seconds_since(t0);
  if (o.codec != snapshot::CodecStatus::kOk) {
    ++counters_.codec_failed;
    o.error = std::string("snapshot: ") + std::string(snapshot::to_string(o.codec));
    return o;
  }
  ++counters_.snapshots;
  o.snapshot = snapshot_.get();
  return o;
}

const PipelineOutput& Pipeline::process(const RgbdFrame& frame) {
  front(frame, sync_front_);
  return back(sync_front_);
}

}  // namespace imp::host
