// The segmented object's point cloud, as the FEM tracker consumes it.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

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

}  // namespace imp::host
