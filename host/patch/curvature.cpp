#include "host/patch/curvature.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace imp::host {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct FaceFrame {
  Vec3 t1;
  Vec3 t2;
  Vec3 n;
  double area = 0.0;
};

FaceFrame face_frame(const Vec3& a, const Vec3& b, const Vec3& c) {
  FaceFrame f;
  const Vec3 cross = (b - a).cross(c - a);
  f.area = 0.5 * cross.norm();
  f.n = cross.normalized();
  f.t1 = (b - a).normalized();
  f.t2 = f.n.cross(f.t1);
  return f;
}

/// II in the face frame, least squares over the three edges: II·[e·t1, e·t2] = [Δn·t1, Δn·t2].
Eigen::Matrix2d fit_second_fundamental_form(const std::array<Vec3, 3>& p,
                                            const std::array<Vec3, 3>& n, const FaceFrame& f) {
  // Unknowns x = (a, b, c) of II = [[a, b], [b, c]]; each edge gives two rows.
  Eigen::Matrix3d normal_matrix = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < 3; ++k) {
    const Vec3 e = p[(k + 2) % 3] - p[(k + 1) % 3];
    const Vec3 dn = n[(k + 2) % 3] - n[(k + 1) % 3];
    const double ex = e.dot(f.t1);
    const double ey = e.dot(f.t2);
    const Eigen::RowVector3d row1(ex, ey, 0.0);
    const Eigen::RowVector3d row2(0.0, ex, ey);
    normal_matrix += row1.transpose() * row1 + row2.transpose() * row2;
    rhs += row1.transpose() * dn.dot(f.t1) + row2.transpose() * dn.dot(f.t2);
  }
  const Eigen::Vector3d x = normal_matrix.ldlt().solve(rhs);
  Eigen::Matrix2d ii;
  ii << x(0), x(1), x(1), x(2);
  return ii;
}

}  // namespace

std::vector<FaceCurvature> estimate_face_curvatures(std::span<const Vec3> positions,
                                                    std::span<const std::array<int, 3>> triangles,
                                                    std::span<const Vec3> normals) {
  const std::size_t nv = positions.size();
  std::vector<FaceFrame> frames(triangles.size());
  std::vector<Mat3> vertex_tensor(nv, Mat3::Zero());
  std::vector<double> vertex_weight(nv, 0.0);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const std::array<Vec3, 3> p{positions[static_cast<std::size_t>(tri[0])],
                                positions[static_cast<std::size_t>(tri[1])],
                                positions[static_cast<std::size_t>(tri[2])]};
    const std::array<Vec3, 3> n{normals[static_cast<std::size_t>(tri[0])],
                                normals[static_cast<std::size_t>(tri[1])],
                                normals[static_cast<std::size_t>(tri[2])]};
    frames[t] = face_frame(p[0], p[1], p[2]);
    const FaceFrame& f = frames[t];
    const Eigen::Matrix2d ii = fit_second_fundamental_form(p, n, f);
    Eigen::Matrix<double, 3, 2> basis;
    basis << f.t1, f.t2;
    const Mat3 tensor = basis * ii * basis.transpose();
    for (const int vi : tri) {
      const auto v = static_cast<std::size_t>(vi);
      const Mat3 proj = Mat3::Identity() - normals[v] * normals[v].transpose();
      vertex_tensor[v] += f.area * proj * tensor * proj;
      vertex_weight[v] += f.area;
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (vertex_weight[v] > 0.0) vertex_tensor[v] /= vertex_weight[v];
  }
  std::vector<FaceCurvature> out(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const FaceFrame& f = frames[t];
    const Mat3 mean = (vertex_tensor[static_cast<std::size_t>(tri[0])] +
                       vertex_tensor[static_cast<std::size_t>(tri[1])] +
                       vertex_tensor[static_cast<std::size_t>(tri[2])]) /
                      3.0;
    const double a = f.t1.dot(mean * f.t1);
    const double b = 0.5 * (f.t1.dot(mean * f.t2) + f.t2.dot(mean * f.t1));
    const double c = f.t2.dot(mean * f.t2);
    const double m = 0.5 * (a + c);
    const double r = std::hypot(0.5 * (a - c), b);
    const double phi = 0.5 * std::atan2(2.0 * b, a - c);
    out[t].k_max = m + r;
    out[t].k_min = m - r;
    out[t].direction_max = std::cos(phi) * f.t1 + std::sin(phi) * f.t2;
  }
  return out;
}

}  // namespace imp::host
