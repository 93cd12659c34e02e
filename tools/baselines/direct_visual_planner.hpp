// The paper's baselines DVP and DVPO (Table I): the "direct visual planner" of the authors'
// earlier work, reimplemented to show the contrast with IMP.
//
// The canonical path is mapped straight onto the latest segmented point cloud, with no mesh
// and no memory of earlier frames:
//   1. at the first frame, a plane is fitted (PCA) to the cloud points within `fit_radius_m`
//      of the seed (the pole), its normal oriented along `up`; the seed projected on it is the
//      canonical origin, the projection of `u_hint` on it the canonical u axis;
//   2. each query (u, v) is placed on that plane, q = o + u·e_u + v·e_v;
//   3. the cloud point nearest to q *in the plane* (nearest to the line through q along the
//      plane normal — the cloud read as a height map over the plane) is the surface point;
//   4. the normal is the PCA normal of the cloud points within `normal_radius_m` of that point,
//      oriented like the plane normal;
//   5. tool tip = point + d · n, tool axis (z) = −n: the same offset convention as IMP.
// DVP and DVPO run the same code; they differ only in their input: DVP gets a cloud rendered
// without the robot, DVPO the cloud the camera really sees, with the robot occluding.
//
// Pure functions on host::PointCloud (base frame, metres); no I/O, no PCL.
#pragma once

#include <cstddef>
#include <optional>

#include <Eigen/Core>

#include "host/pointcloud/point_cloud.hpp"

namespace imp::baselines {

struct DvpOptions {
  double fit_radius_m = 0.04;     ///< first-frame plane: points within this of the seed
  double normal_radius_m = 0.01;  ///< local PCA neighbourhood for the normal
  std::size_t min_neighbours = 5; ///< fewer: no normal (the query fails)
};

/// The plane fitted at the first frame, with the canonical axes on it.
struct CanonicalPlane {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  ///< the seed projected on the plane
  Eigen::Vector3d e_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d e_v = Eigen::Vector3d::UnitY();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, along `up`
  std::size_t points_used = 0;
};

/// Why a plan failed (counted by the caller, never thrown).
enum class DvpStatus { kOk, kEmptyCloud, kTooFewPoints, kDegenerate };

/// Fits the canonical plane to `first` around `seed_m`. `up` orients the normal (the outward
/// side), `u_hint` the canonical u axis (must not be parallel to the normal).
[[nodiscard]] DvpStatus fit_canonical_plane(const host::PointCloud& first,
                                            const Eigen::Vector3d& seed_m,
                                            const Eigen::Vector3d& up,
                                            const Eigen::Vector3d& u_hint,
                                            const DvpOptions& options, CanonicalPlane& out);

struct DvpPose {
  Eigen::Vector3d tip_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    ///< tool z = −normal
  Eigen::Vector3d surface_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward, unit
  std::size_t neighbours = 0;
  double lateral_distance_m = 0.0;  ///< in-plane distance from q to the chosen point
};

/// Maps canonical (u, v) [m] at normal offset d [m] onto `cloud` (base frame).
[[nodiscard]] DvpStatus plan_direct(const CanonicalPlane& plane, const host::PointCloud& cloud,
                                    const Eigen::Vector2d& uv_m, double offset_m,
                                    const DvpOptions& options, DvpPose& out);

/// The PCA normal (smallest-eigenvalue eigenvector) of `cloud` points within `radius_m` of
/// `at_m`, oriented so that it points along `orient`. Returns kTooFewPoints below
/// `min_points`, kDegenerate for collinear neighbourhoods.
[[nodiscard]] DvpStatus local_normal(const host::PointCloud& cloud, const Eigen::Vector3d& at_m,
                                     double radius_m, std::size_t min_points,
                                     const Eigen::Vector3d& orient, Eigen::Vector3d& normal,
                                     std::size_t& used);

/// A stateful convenience wrapper: fits the plane on the first cloud it sees, then plans.
class DirectVisualPlanner {
 public:
  DirectVisualPlanner(const Eigen::Vector3d& seed_m, const Eigen::Vector3d& up,
                      const Eigen::Vector3d& u_hint, DvpOptions options = {});
  /// The first call that succeeds in fitting fixes the plane; later calls only plan.
  [[nodiscard]] DvpStatus plan(const host::PointCloud& cloud, const Eigen::Vector2d& uv_m,
                               double offset_m, DvpPose& out);
  [[nodiscard]] bool has_plane() const { return has_plane_; }
  [[nodiscard]] const CanonicalPlane& plane() const { return plane_; }
  /// Failed plans so far (any status other than kOk).
  [[nodiscard]] std::size_t failures() const { return failures_; }

 private:
  Eigen::Vector3d seed_m_, up_, u_hint_;
  DvpOptions options_;
  CanonicalPlane plane_;
  bool has_plane_ = false;
  std::size_t failures_ = 0;
};

}  // namespace imp::baselines
