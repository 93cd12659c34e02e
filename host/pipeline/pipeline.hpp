// The host pipeline (DESIGN.md §6): camera frame → segmentation → point cloud → FEM tracking →
// surface patch (SCS once, DCS every frame) → compact snapshot.
//
//   Pipeline pipeline(config);                    // builds every stage (may throw)
//   const PipelineOutput& out = pipeline.process(frame);
//   if (out.topology) publish_topology(*out.topology);   // once per session
//   if (out.snapshot) publish_snapshot(*out.snapshot, wire_size(out.state->vertex_count));
//
// Synchronous mode, process(): the stages run one after the other on the caller's thread. With
// frames from a virtual clock (the in-process dry run) the outputs are deterministic. The two
// halves are also callable on their own — front(): segmentation and point cloud; back():
// tracking, patch, DEM and snapshot — which is what OverlappedPipeline (overlapped_pipeline.hpp)
// runs on two threads so that frame k+1 is segmented while frame k is tracked.
//
// Sessions: the patch is selected on the first frame the tracker fits (kTracked or
// kRegistered); that frame's output carries the MeshTopology. reset() starts a new session
// (session id + 1; tracker, segmenter and patch start over).
//
// Failures never throw out of process()/front()/back(): a malformed frame, a lost
// segmentation, an unusable cloud, a failed DEM or a snapshot the codec refuses are counted
// (PipelineCounters) and the frame gives no snapshot; `error` says why.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "host/camera/mask.hpp"
#include "host/camera/rgbd_frame.hpp"
#include "host/patch/surface_patch.hpp"
#include "host/pipeline/pipeline_config.hpp"
#include "host/pipeline/tracking_stage.hpp"
#include "host/pointcloud/point_cloud.hpp"
#include "host/segmentation/segmenter.hpp"
#include "host/snapshot/snapshot_builder.hpp"
#include "host/surface/fitted_normals.hpp"
#include "shared/geometry/mesh_model.hpp"
#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::host {

/// Wall time spent in each stage of one frame [s] (steady clock, whatever the run's clock).
struct StageTimes {
  double segmentation_s = 0.0;
  double point_cloud_s = 0.0;
  double tracking_s = 0.0;
  double patch_s = 0.0;     ///< selection (first frame) or DCS update
  double snapshot_s = 0.0;
  /// CPU time of the calling thread in front() and in back() [s]: the cost without the waits
  /// of a loaded machine (the wall times above include them).
  double front_cpu_s = 0.0;
  double back_cpu_s = 0.0;
  [[nodiscard]] double total_s() const {
    return segmentation_s + point_cloud_s + tracking_s + patch_s + snapshot_s;
  }
};

/// Counted outcomes since construction.
struct PipelineCounters {
  std::uint64_t frames = 0;             ///< frames given to front()/process()
  std::uint64_t rejected_frames = 0;    ///< malformed frames (buffers not matching the size)
  std::uint64_t segmentation_lost = 0;  ///< segmentation found no object
  std::uint64_t tracking_no_data = 0;   ///< tracker: kNoData
  std::uint64_t tracking_lost = 0;      ///< tracker: kLost or kBadInput
  std::uint64_t selection_failed = 0;   ///< patch selection threw (retried next frame)
  std::uint64_t patch_failed = 0;       ///< DCS update failed
  std::uint64_t codec_failed = 0;       ///< snapshot encoding refused the state
  std::uint64_t snapshots = 0;          ///< snapshots produced
  std::uint64_t sessions = 0;           ///< topologies produced
  std::uint64_t frames_with_tool = 0;   ///< frames whose cloud kept clear of a tool point
  std::uint64_t points_near_tool = 0;   ///< cloud points dropped near the tool, all frames
};

/// What front() hands to back(): the frame's metadata, depth and cloud.
struct FrontResult {
  std::uint64_t frame_sequence = 0;
  std::int64_t capture_time_ns = 0;
  CameraModel camera;
  std::vector<std::uint16_t> depth;  ///< the frame's depth image (the tracker's occlusion test)
  Mask mask;
  PointCloud cloud;
  SegmentationResult segmentation;
  PointCloudStats cloud_stats;
  StageTimes times;
  bool ok = false;    ///< false: the frame was rejected (error says why); back() skips it
  std::string error;
};

/// One frame's result. Pointers refer to the pipeline's buffers, valid until the next back()
/// (or process()) call; null when the frame produced none.
struct PipelineOutput {
  std::uint64_t frame_sequence = 0;
  std::int64_t capture_time_ns = 0;
  SegmentationResult segmentation;
  TrackStatus tracking = TrackStatus::kNoData;
  PatchUpdate patch;
  snapshot::CodecStatus codec = snapshot::CodecStatus::kOk;
  /// The MeshTopology of a new session (geo::PatchTopology carries the session id).
  const geo::PatchTopology* topology = nullptr;
  const geo::PatchState* state = nullptr;            ///< positions, normals, DCS of this frame
  const proto::snapshot::Snapshot* snapshot = nullptr;
  TrackingQuality quality;
  const TrackedFrame* tracked = nullptr;              ///< the tracker's full result
  StageTimes times;
  std::string error;  ///< why there is no snapshot (empty when there is one)
};

class Pipeline {
 public:
  using Clock = SnapshotBuilder::Clock;

  /// Builds every stage from `config`: the object mesh, the FEM tracker, segmenter and point
  /// cloud builder. `clock` stamps the snapshots' publish time (default: CLOCK_MONOTONIC; the
  /// dry run passes its virtual clock).
  /// @throws std::invalid_argument, MeshFileError, config errors of the stages.
  explicit Pipeline(const PipelineConfig& config, Clock clock = {});
  /// The same with another tracking stage (tests: a ground-truth stand-in).
  Pipeline(const PipelineConfig& config, std::unique_ptr<TrackingStage> tracker, Clock clock = {});
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// Both halves on the calling thread.
  const PipelineOutput& process(const RgbdFrame& frame);

  /// Segmentation and point cloud of `frame` into `out` (its buffers are reused).
  /// Touches only the segmenter and the cloud builder, so it may run concurrently with back().
  void front(const RgbdFrame& frame, FrontResult& out);
  /// Tracking, patch/DEM and snapshot of a front() result. Not concurrently with itself.
  const PipelineOutput& back(const FrontResult& in);

  /// A new session: tracker back to `T_base_mesh` of the configuration, segmentation from its
  /// prior, the patch selected again on the next fitted frame.
  void reset();

  [[nodiscard]] const PipelineCounters& counters() const { return counters_; }
  [[nodiscard]] const PipelineConfig& config() const { return config_; }
  [[nodiscard]] std::uint64_t session_id() const { return session_id_; }
  /// The current session's patch, once selected.
  [[nodiscard]] const SurfacePatch* patch() const { return patch_.get(); }
  [[nodiscard]] TrackingStage& tracker() { return *tracker_; }

 private:
  PipelineOutput& back_stages(const FrontResult& in);
  /// The tracked surface's triangles over its vertices (selection_mesh_.triangles), built once.
  const std::vector<std::array<int, 3>>& surface_triangles();
  /// The normals the patch gets: the tracker's, or fitted over k rings (patch.normal_rings).
  std::span<const Eigen::Vector3d> patch_normals(const TrackedFrame& tf);

  PipelineConfig config_;
  std::unique_ptr<TrackingStage> tracker_;
  Segmenter segmenter_;
  PointCloudBuilder cloud_builder_;
  SnapshotBuilder snapshot_builder_;
  std::unique_ptr<SurfacePatch> patch_;
  std::unique_ptr<geo::PatchState> state_;
  std::unique_ptr<proto::snapshot::Snapshot> snapshot_;
  std::uint64_t session_id_ = 1;
  FrontResult sync_front_;
  PipelineOutput output_;
  PipelineCounters counters_;
  TriangleMesh selection_mesh_;  ///< scratch for the patch selection
  std::unique_ptr<FittedNormals> normal_fitter_;  ///< built on the first tracked frame
  std::vector<Eigen::Vector3d> fitted_normals_;
};

/// The tracking stage of a configuration: FemTrackingStage on build_object_mesh(config.object)
/// at object_pose(config.object).
[[nodiscard]] std::unique_ptr<TrackingStage> make_fem_tracking_stage(const PipelineConfig& config);

}  // namespace imp::host
