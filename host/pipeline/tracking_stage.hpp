// The tracking stage as the pipeline sees it: a cloud in, a tracked surface out.
//
// The shipped pipeline uses FemTrackingStage (the FEM tracker of host/tracking). The interface
// exists so that tests can feed the rest of the pipeline (patch, DEM, snapshots) from a
// stand-in, e.g. the simulator's ground truth, and check it in isolation.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <Eigen/Geometry>

#include "host/camera/rgbd_frame.hpp"
#include "host/mesh/surface_extraction.hpp"
#include "host/pointcloud/point_cloud.hpp"
#include "host/tracking/fem_tracker.hpp"

namespace imp::host {

class TrackingStage {
 public:
  virtual ~TrackingStage() = default;
  TrackingStage() = default;
  TrackingStage(const TrackingStage&) = delete;
  TrackingStage& operator=(const TrackingStage&) = delete;

  /// One frame (see FemTracker::track): never throws; the result stays valid until the next
  /// call. Per-vertex arrays follow surface().vertex_nodes.
  virtual const TrackedFrame& track(const PointCloud& cloud, const CameraModel& camera,
                                    std::span<const std::uint16_t> depth) = 0;
  /// The tracked outer surface: fixed for the stage's life (constant cardinality).
  [[nodiscard]] virtual const SurfaceMesh& surface() const = 0;
};

/// The FEM tracker behind the stage interface.
class FemTrackingStage final : public TrackingStage {
 public:
  /// @throws std::invalid_argument / MeshFileError for an unusable mesh or configuration.
  FemTrackingStage(const TetMesh& mesh, const Eigen::Isometry3d& T_base_mesh,
                   const FemTrackerConfig& config)
      : tracker_(mesh, T_base_mesh, config) {}

  const TrackedFrame& track(const PointCloud& cloud, const CameraModel& camera,
                            std::span<const std::uint16_t> depth) override {
    return tracker_.track(cloud, camera, depth);
  }
  [[nodiscard]] const SurfaceMesh& surface() const override { return tracker_.surface(); }
  [[nodiscard]] FemTracker& tracker() { return tracker_; }

 private:
  FemTracker tracker_;
};

}  // namespace imp::host
