// The segmented object's point cloud, as the FEM tracker consumes it, and the stage that builds it
// from an RGB-D frame and the segmentation mask:
//
//   1. back-projection of every masked pixel with valid depth through the pinhole intrinsics
//      (p_camera = ((u − cx)·z/fx, (v − cy)·z/fy, z), z = depth counts × depth_unit_m), and the
//      transform into the robot base frame with the camera extrinsics (p_base = T_base_camera ·
//      p_camera);
//   2. a per-point weight in [0, 1] from the Euclidean distance transform of the mask: a pixel d
//      pixels from the nearest non-object pixel weighs min(1, d / contour_falloff_px) (depth is
//      least reliable at the silhouette: mixed pixels, the arm's shadow);
//   2b. when the frame carries the tool's position and tool_clearance_m > 0, points within that
//      distance of it are dropped (a robot self-filter around the tool): what the camera sees
//      there is the tool itself, pixels mixed with it, or the surface the tool presses in — none
//      of them the object's own shape, which the tracker should follow there by its elasticity;
//   3. a voxel filter (PCL VoxelGrid, base-frame axes): one point per occupied voxel at the
//      centroid of its points, weight = the mean of theirs, pixel = the pixel of the member
//      nearest that centroid;
//   4. statistical outlier removal: a point whose mean distance to its k nearest neighbours
//      exceeds the cloud's mean of that by more than stddev_mul standard deviations is dropped
//      (flying pixels at depth edges, speckle). Two neighbour searches give the same statistic:
//      kGrid (default) searches a grid of cell size outlier_cell_m ring by ring around the
//      point's cell until its k nearest are certain, at most 4 rings out (a neighbour not found
//      by then counts as 4 cells away, a lower bound, so isolated points still stand out); it
//      equals kKdTree's statistic wherever the k nearest lie within that reach and costs about a
//      sixth of it (point_cloud_bench). kKdTree is PCL's StatisticalOutlierRemoval with its
//      FLANN k-d tree (exact k nearest neighbours).
//
// Host code: configuration errors and malformed frames throw std::invalid_argument naming the
// field or the sizes. The builder keeps its buffers, so after the first frames it reuses them;
// PCL headers stay inside point_cloud.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "host/camera/mask.hpp"
#include "host/camera/rgbd_frame.hpp"
#include "shared/config/config.hpp"

namespace imp::host {

/// Points of the segmented object in the robot base frame [m], with a per-point confidence in
/// [0, 1] that falls off towards the mask contour (depth is least reliable there) and the pixel
/// each point came from (after voxel filtering: a representative pixel of its voxel).
struct PointCloud {
  std::int64_t capture_time_ns = 0;
  std::vector<Eigen::Vector3f> points;
  std::vector<float> weights;
  std::vector<std::uint32_t> pixels;  ///< v * width + u

  [[nodiscard]] std::size_t size() const { return points.size(); }
  void clear() {
    points.clear();
    weights.clear();
    pixels.clear();
  }
};

struct PointCloudConfig {
  double min_depth_m = 0.1;  ///< depth outside [min, max] is ignored (sensor range)
  double max_depth_m = 3.0;
  double voxel_size_m = 0.003;      ///< edge of the voxel filter's cubes; 0: no voxel filter
  int outlier_neighbours = 12;      ///< k of the statistical outlier removal; 0: no removal
  double outlier_stddev_mul = 2.0;  ///< threshold in standard deviations of the mean distance
  enum class OutlierSearch { kGrid, kKdTree };
  OutlierSearch outlier_search = OutlierSearch::kGrid;
  double outlier_cell_m = 0.0;  ///< kGrid's cell size; 0: 2 × voxel_size_m (6 mm without voxels)
  double contour_falloff_px = 6.0;  ///< distance from the contour at which the weight reaches 1
  double min_weight = 0.0;          ///< points lighter than this are dropped before voxelising
  double tool_clearance_m = 0.0;    ///< points this near the frame's tool position are dropped
};

void bind(config::Section& s, PointCloudConfig& config);

/// What one build did (counts of points after each step).
struct PointCloudStats {
  std::size_t masked_pixels = 0;   ///< object pixels in the mask
  std::size_t back_projected = 0;  ///< of them kept: in range, heavy enough, clear of the tool
  bool tool_cleared = false;       ///< a finite tool point was given and tool_clearance_m > 0
  std::size_t near_tool = 0;       ///< dropped within tool_clearance_m of the tool point
  std::size_t after_voxel = 0;
  std::size_t outliers_removed = 0;
};

/// The stage with its workspace: configure once, then build() frame after frame.
class PointCloudBuilder {
 public:
  /// @throws std::invalid_argument naming the field when the configuration is inconsistent.
  explicit PointCloudBuilder(const PointCloudConfig& config);
  ~PointCloudBuilder();
  PointCloudBuilder(PointCloudBuilder&&) noexcept;
  PointCloudBuilder& operator=(PointCloudBuilder&&) noexcept;
  PointCloudBuilder(const PointCloudBuilder&) = delete;
  PointCloudBuilder& operator=(const PointCloudBuilder&) = delete;

  /// Builds the cloud of the object pixels of `mask` in `frame`, with `camera`'s intrinsics,
  /// depth unit and T_base_camera, into `out` (cleared first; capture_time_ns = the frame's).
  /// @throws std::invalid_argument when the mask's or the depth buffer's size differs from the
  ///         camera's image size.
  PointCloudStats build(const RgbdFrame& frame, const Mask& mask, const CameraModel& camera,
                        PointCloud& out);
  /// The same with the frame's own camera model.
  PointCloudStats build(const RgbdFrame& frame, const Mask& mask, PointCloud& out) {
    return build(frame, mask, frame.camera, out);
  }

  [[nodiscard]] const PointCloudConfig& config() const { return config_; }

 private:
  struct Impl;
  PointCloudConfig config_;
  std::unique_ptr<Impl> impl_;
};

/// One-shot form of PointCloudBuilder::build (allocates a workspace per call).
PointCloudStats build_point_cloud(const RgbdFrame& frame, const Mask& mask,
                                  const CameraModel& camera, const PointCloudConfig& config,
                                  PointCloud& out);

}  // namespace imp::host
