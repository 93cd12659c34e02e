#include "host/fem/corotational_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "shared/rt/work_sharing.hpp"

namespace imp::host::fem {

namespace {
// Work per shared chunk: some 10–50 µs, so that a helper's claim costs nothing beside it.
constexpr std::size_t kElementsPerChunk = 128;
constexpr std::size_t kNodesPerChunk = 256;
constexpr std::size_t kBlocksPerChunk = 256;
}  // namespace

std::array<double, 2> lame_parameters(const Material& m) {
  const double e = m.young_modulus_pa;
  const double nu = m.poisson_ratio;
  return {e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu))};
}

CorotationalModel::CorotationalModel(const TetMesh& rest, const Material& material)
    : rest_(rest.nodes), tets_(rest.tets) {
  if (!(material.young_modulus_pa > 0.0) || !std::isfinite(material.young_modulus_pa) ||
      !(material.poisson_ratio > -1.0) || !(material.poisson_ratio < 0.5) ||
      !(material.density_kg_m3 > 0.0) || !std::isfinite(material.density_kg_m3)) {
    throw std::invalid_argument("co-rotational FEM: need Young's modulus > 0 (got " +
                                std::to_string(material.young_modulus_pa) +
                                " Pa), Poisson ratio in (-1, 0.5) (got " +
                                std::to_string(material.poisson_ratio) + ") and density > 0 (got " +
                                std::to_string(material.density_kg_m3) + " kg/m^3)");
  }
  validate(rest, "co-rotational FEM mesh");
  const auto [lambda, mu] = lame_parameters(material);
  const std::size_t m = tets_.size();
  rest_shape_inverse_.resize(m);
  stiffness_.resize(m);
  slots_.resize(m);
  rotation_.assign(m, Mat3::Identity());
  mass_.assign(rest_.size(), 0.0);
  pattern_ = BlockSparseMatrix(rest_.size(), tets_);
  for (std::size_t e = 0; e < m; ++e) {
    const Tet& t = tets_[e];
    const Vec3& x0 = rest_[static_cast<std::size_t>(t[0])];
    Mat3 dm;
    for (int k = 0; k < 3; ++k)
      dm.col(k) = rest_[static_cast<std::size_t>(t[static_cast<std::size_t>(k) + 1])] - x0;
    const double volume = dm.determinant() / 6.0;
    const Mat3 dm_inv = dm.inverse();
    rest_shape_inverse_[e] = dm_inv;
    // Shape-function gradients: rows of Dm⁻¹ for corners 1..3; corner 0 balances them.
    std::array<Vec3, 4> g;
    for (int k = 0; k < 3; ++k)
      g[static_cast<std::size_t>(k) + 1] = dm_inv.row(k).transpose();
    g[0] = -(g[1] + g[2] + g[3]);
    for (std::size_t i = 0; i < 4; ++i) {
      for (std::size_t j = 0; j < 4; ++j) {
        stiffness_[e][4 * i + j] =
            volume * (lambda * g[i] * g[j].transpose() + mu * g[j] * g[i].transpose() +
                      mu * g[i].dot(g[j]) * Mat3::Identity());
        slots_[e][4 * i + j] = pattern_.slot(t[i], t[j]);
      }
      mass_[static_cast<std::size_t>(t[i])] += material.density_kg_m3 * volume / 4.0;
    }
  }
  for (std::size_t i = 0; i < mass_.size(); ++i) {
    if (mass_[i] == 0.0) {
      throw std::invalid_argument("co-rotational FEM mesh: node " + std::to_string(i) +
                                  " belongs to no tetrahedron");
    }
  }
  // The gather lists: what each block and each node sums, in element order (a counting sort
  // over elements taken in ascending order keeps that order within each bucket).
  const auto bucket = [m](std::size_t buckets, std::size_t per_element, auto key,
                          std::vector<int>& start, std::vector<int>& terms) {
    start.assign(buckets + 1, 0);
    for (std::size_t e = 0; e < m; ++e)
      for (std::size_t k = 0; k < per_element; ++k)
        ++start[static_cast<std::size_t>(key(e, k)) + 1];
    for (std::size_t b = 0; b < buckets; ++b)
      start[b + 1] += start[b];
    terms.resize(static_cast<std::size_t>(start[buckets]));
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t e = 0; e < m; ++e)
      for (std::size_t k = 0; k < per_element; ++k)
        terms[static_cast<std::size_t>(fill[static_cast<std::size_t>(key(e, k))]++)] =
            static_cast<int>(e * per_element + k);
  };
  bucket(
      pattern_.block_count(), 16, [this](std::size_t e, std::size_t k) { return slots_[e][k]; },
      slot_terms_start_, slot_terms_);
  bucket(
      rest_.size(), 4, [this](std::size_t e, std::size_t i) { return tets_[e][i]; },
      node_terms_start_, node_terms_);
  rotation_change_.assign(m, 0.0);
  corner_force_.assign(4 * m, Vec3::Zero());
}

void CorotationalModel::reset_rotations() {
  for (auto& r : rotation_)
    r.setIdentity();
}

double CorotationalModel::update_rotations(std::span<const Vec3> x, int max_iterations,
                                           double tolerance_rad) {
  rt::for_each_shared(
      ws_, tets_.size(), kElementsPerChunk, [&](std::size_t first, std::size_t last) {
        for (std::size_t e = first; e < last; ++e) {
          const Tet& t = tets_[e];
          const Vec3& x0 = x[static_cast<std::size_t>(t[0])];
          Mat3 ds;
          for (int k = 0; k < 3; ++k)
            ds.col(k) = x[static_cast<std::size_t>(t[static_cast<std::size_t>(k) + 1])] - x0;
          const Mat3 f = ds * rest_shape_inverse_[e];
          Mat3& r = rotation_[e];
          double w = 0.0;
          for (int it = 0; it < max_iterations; ++it) {
            const Vec3 omega =
                (r.col(0).cross(f.col(0)) + r.col(1).cross(f.col(1)) + r.col(2).cross(f.col(2))) /
                (std::abs(r.col(0).dot(f.col(0)) + r.col(1).dot(f.col(1)) +
                          r.col(2).dot(f.col(2))) +
                 1e-9);
            w = omega.norm();
            if (w < tolerance_rad) break;
            r = Eigen::AngleAxisd(w, omega / w).toRotationMatrix() * r;
          }
          // Keep R orthonormal against round-off accumulated over many frames.
          const Eigen::Quaterniond q(r);
          r = q.normalized().toRotationMatrix();
          rotation_change_[e] = w;
        }
      });
  double worst = 0.0;
  for (const double w : rotation_change_)
    worst = std::max(worst, w);
  return worst;
}

void CorotationalModel::add_forces(std::span<const Vec3> x, std::span<Vec3> f) const {
  // Per element corner, then per node in element order: the serial scatter's sums exactly.
  rt::for_each_shared(ws_, tets_.size(), kElementsPerChunk,
                      [&](std::size_t first, std::size_t last) {
                        for (std::size_t e = first; e < last; ++e) {
                          const Tet& t = tets_[e];
                          const Mat3& r = rotation_[e];
                          std::array<Vec3, 4> u;
                          for (std::size_t j = 0; j < 4; ++j) {
                            const auto n = static_cast<std::size_t>(t[j]);
                            u[j] = r.transpose() * x[n] - rest_scale_ * rest_[n];
                          }
                          for (std::size_t i = 0; i < 4; ++i) {
                            Vec3 sum = Vec3::Zero();
                            for (std::size_t j = 0; j < 4; ++j)
                              sum.noalias() += stiffness_[e][4 * i + j] * u[j];
                            corner_force_[4 * e + i] = rest_scale_ * (r * sum);
                          }
                        }
                      });
  rt::for_each_shared(ws_, rest_.size(), kNodesPerChunk, [&](std::size_t first, std::size_t last) {
    for (std::size_t n = first; n < last; ++n) {
      const auto end = static_cast<std::size_t>(node_terms_start_[n + 1]);
      for (auto c = static_cast<std::size_t>(node_terms_start_[n]); c < end; ++c)
        f[n] -= corner_force_[static_cast<std::size_t>(node_terms_[c])];
    }
  });
}

void CorotationalModel::add_stiffness(BlockSparseMatrix& a, double scale) const {
  const double s = scale * rest_scale_;
  rt::for_each_shared(
      ws_, slot_terms_start_.size() - 1, kBlocksPerChunk, [&](std::size_t first, std::size_t last) {
        for (std::size_t b = first; b < last; ++b) {
          Mat3& block = a.block(static_cast<int>(b));
          const auto end = static_cast<std::size_t>(slot_terms_start_[b + 1]);
          for (auto c = static_cast<std::size_t>(slot_terms_start_[b]); c < end; ++c) {
            const auto term = static_cast<std::size_t>(slot_terms_[c]);
            const std::size_t e = term / 16;
            const Mat3& r = rotation_[e];
            block.noalias() += s * (r * stiffness_[e][term % 16] * r.transpose());
          }
        }
      });
}

void CorotationalModel::add_mass(BlockSparseMatrix& a, double scale) const {
  for (std::size_t i = 0; i < mass_.size(); ++i) {
    a.block(a.diagonal_slot(i)).diagonal().array() += scale * mass_[i];
  }
}

}  // namespace imp::host::fem
