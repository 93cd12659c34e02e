#include "tools/baselines/direct_visual_planner.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace imp::baselines {
namespace {

struct Pca {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d smallest = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // ascending
  std::size_t count = 0;
};

/// PCA of the cloud points within `radius` of `at` (two passes: mean, then covariance).
Pca pca_within(const host::PointCloud& cloud, const Eigen::Vector3d& at, double radius) {
  Pca p;
  const double r2 = radius * radius;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& pf : cloud.points) {
    const Eigen::Vector3d q = pf.cast<double>();
    if (!q.allFinite() || (q - at).squaredNorm() > r2) continue;
    sum += q;
    ++p.count;
  }
  if (p.count == 0) return p;
  p.mean = sum / static_cast<double>(p.count);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& pf : cloud.points) {
    const Eigen::Vector3d q = pf.cast<double>();
    if (!q.allFinite() || (q - at).squaredNorm() > r2) continue;
    const Eigen::Vector3d d = q - p.mean;
    cov.noalias() += d * d.transpose();
  }
  cov /= static_cast<double>(p.count);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  p.eigenvalues = es.eigenvalues();
  p.smallest = es.eigenvectors().col(0);
  return p;
}

/// A neighbourhood is degenerate (a line or a point) when its middle eigenvalue vanishes.
bool degenerate(const Pca& p) {
  return !(p.eigenvalues[1] > 1e-12 * std::max(1.0, p.eigenvalues[2])) ||
         !p.smallest.allFinite();
}

}  // namespace

DvpStatus local_normal(const host::PointCloud& cloud, const Eigen::Vector3d& at_m,
                       double radius_m, std::size_t min_points, const Eigen::Vector3d& orient,
                       Eigen::Vector3d& normal, std::size_t& used) {
  const Pca p = pca_within(cloud, at_m, radius_m);
  used = p.count;
  if (p.count < std::max<std::size_t>(3, min_points)) return DvpStatus::kTooFewPoints;
  if (degenerate(p)) return DvpStatus::kDegenerate;
  normal = p.smallest.normalized();
  if (normal.dot(orient) < 0.0) normal = -normal;
  return DvpStatus::kOk;
}

DvpStatus fit_canonical_plane(const host::PointCloud& first, const Eigen::Vector3d& seed_m,
                              const Eigen::Vector3d& up, const Eigen::Vector3d& u_hint,
                              const DvpOptions& options, CanonicalPlane& out) {
  if (first.points.empty()) return DvpStatus::kEmptyCloud;
  if (!seed_m.allFinite() || !up.allFinite() || !u_hint.allFinite() || !(up.norm() > 0.0)) {
    return DvpStatus::kDegenerate;
  }
  const Pca p = pca_within(first, seed_m, options.fit_radius_m);
  out.points_used = p.count;
  if (p.count < std::max<std::size_t>(3, options.min_neighbours)) return DvpStatus::kTooFewPoints;
  if (degenerate(p)) return DvpStatus::kDegenerate;
  Eigen::Vector3d n = p.smallest.normalized();
  if (n.dot(up) < 0.0) n = -n;
  const Eigen::Vector3d u = u_hint - u_hint.dot(n) * n;
  if (!(u.norm() > 1e-9)) return DvpStatus::kDegenerate;
  out.normal = n;
  out.e_u = u.normalized();
  out.e_v = n.cross(out.e_u);
  // The seed lies on the surface; its projection on the plane is the canonical origin.
  out.origin_m = seed_m - (seed_m - p.mean).dot(n) * n;
  return DvpStatus::kOk;
}

DvpStatus plan_direct(const CanonicalPlane& plane, const host::PointCloud& cloud,
                      const Eigen::Vector2d& uv_m, double offset_m, const DvpOptions& options,
                      DvpPose& out) {
  if (cloud.points.empty()) return DvpStatus::kEmptyCloud;
  if (!uv_m.allFinite() || !std::isfinite(offset_m)) return DvpStatus::kDegenerate;
  const Eigen::Vector3d q = plane.origin_m + uv_m.x() * plane.e_u + uv_m.y() * plane.e_v;
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_i = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d d = cloud.points[i].cast<double>() - q;
    if (!d.allFinite()) continue;
    const double h = d.dot(plane.normal);
    const double lateral2 = d.squaredNorm() - h * h;
    if (lateral2 < best) {
      best = lateral2;
      best_i = i;
    }
  }
  if (!std::isfinite(best)) return DvpStatus::kEmptyCloud;
  const Eigen::Vector3d point = cloud.points[best_i].cast<double>();
  Eigen::Vector3d n;
  std::size_t used = 0;
  const DvpStatus st = local_normal(cloud, point, options.normal_radius_m,
                                    options.min_neighbours, plane.normal, n, used);
  out.neighbours = used;
  if (st != DvpStatus::kOk) return st;
  out.surface_point_m = point;
  out.normal = n;
  out.tip_m = point + offset_m * n;
  out.axis = -n;
  out.lateral_distance_m = std::sqrt(std::max(0.0, best));
  return DvpStatus::kOk;
}

DirectVisualPlanner::DirectVisualPlanner(const Eigen::Vector3d& seed_m, const Eigen::Vector3d& up,
                                         const Eigen::Vector3d& u_hint, DvpOptions options)
    : seed_m_(seed_m), up_(up), u_hint_(u_hint), options_(options) {}

DvpStatus DirectVisualPlanner::plan(const host::PointCloud& cloud, const Eigen::Vector2d& uv_m,
                                    double offset_m, DvpPose& out) {
  if (!has_plane_) {
    const DvpStatus st = fit_canonical_plane(cloud, seed_m_, up_, u_hint_, options_, plane_);
    if (st != DvpStatus::kOk) {
      ++failures_;
      return st;
    }
    has_plane_ = true;
  }
  const DvpStatus st = plan_direct(plane_, cloud, uv_m, offset_m, options_, out);
  if (st != DvpStatus::kOk) ++failures_;
  return st;
}

}  // namespace imp::baselines
