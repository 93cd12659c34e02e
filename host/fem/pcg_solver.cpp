#include "host/fem/pcg_solver.hpp"

#include <Eigen/LU>
#include <cmath>

namespace imp::host::fem {

PcgSolver::PcgSolver(std::size_t node_count) { resize(node_count); }

void PcgSolver::resize(std::size_t node_count) {
  r_.assign(node_count, Vec3::Zero());
  d_.assign(node_count, Vec3::Zero());
  q_.assign(node_count, Vec3::Zero());
  s_.assign(node_count, Vec3::Zero());
  precond_.assign(node_count, Mat3::Identity());
}

CgResult PcgSolver::solve(const BlockSparseMatrix& a, std::span<const Vec3> b, std::span<Vec3> x,
                          std::span<const Mat3> filter, const CgSettings& settings) {
  const std::size_t n = a.block_rows();
  const bool filtered = !filter.empty();
  const auto project = [&](std::size_t i, const Vec3& v) -> Vec3 {
    return filtered ? Vec3(filter[i] * v) : v;
  };
  // Block-Jacobi on the filtered diagonal; constrained directions get the identity.
  for (std::size_t i = 0; i < n; ++i) {
    Mat3 d = a.diagonal(i);
    if (filtered) {
      const Mat3& s = filter[i];
      d = s * d * s + (Mat3::Identity() - s);
    }
    bool ok = false;
    Mat3 inv;
    double det = 0.0;
    d.computeInverseAndDetWithCheck(inv, det, ok, 1e-300);
    precond_[i] = (ok && std::isfinite(det)) ? inv : Mat3::Identity();
  }
  double b_norm2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = project(i, x[i]);
    b_norm2 += project(i, b[i]).squaredNorm();
  }
  CgResult result;
  if (b_norm2 == 0.0) {
    for (std::size_t i = 0; i < n; ++i) x[i].setZero();
    result.converged = true;
    return result;
  }
  a.multiply(x, q_, ws_);
  double delta = 0.0;
  double r_norm2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    r_[i] = project(i, b[i] - q_[i]);
    d_[i] = project(i, precond_[i] * r_[i]);
    delta += r_[i].dot(d_[i]);
    r_norm2 += r_[i].squaredNorm();
  }
  const double tol2 = settings.relative_tolerance * settings.relative_tolerance * b_norm2;
  int it = 0;
  while (it < settings.max_iterations && r_norm2 > tol2) {
    a.multiply(d_, q_, ws_);
    double dq = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      q_[i] = project(i, q_[i]);
      dq += d_[i].dot(q_[i]);
    }
    if (!(dq > 0.0)) break;  // not positive definite on this direction (or breakdown)
    const double alpha = delta / dq;
    double delta_new = 0.0;
    r_norm2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += alpha * d_[i];
      r_[i] -= alpha * q_[i];
      s_[i] = project(i, precond_[i] * r_[i]);
      delta_new += r_[i].dot(s_[i]);
      r_norm2 += r_[i].squaredNorm();
    }
    const double beta = delta_new / delta;
    delta = delta_new;
    for (std::size_t i = 0; i < n; ++i) d_[i] = s_[i] + beta * d_[i];
    ++it;
  }
  result.iterations = it;
  result.relative_residual = std::sqrt(r_norm2 / b_norm2);
  result.converged = r_norm2 <= tol2;
  return result;
}

}  // namespace imp::host::fem
