// Co-rotational linear elasticity on linear tetrahedra (Müller & Gross 2004; the tracker of
// Petit et al., paper refs [24], [25]).
//
// Each element e keeps its rest corners X_e and linear stiffness K_e (12×12, as 4×4 blocks of
// 3×3). At the current corners x_e its rotation R_e is the rotational part of the deformation
// gradient F = [x1−x0, x2−x0, x3−x0]·[X1−X0, X2−X0, X3−X0]⁻¹, and the elastic force is
//   f_e = −R_e K_e (R_eᵀ x_e − X_e),      tangent stiffness ≈ R_e K_e R_eᵀ (R_e held fixed),
// which vanishes for any rigid motion of the element (whatever the angle) and equals linear
// elasticity for small rotations. R_e comes from the robust iterative method of Müller et al.,
// "A Robust Method to Extract the Rotational Part of Deformations" (MIG 2016), warm-started from
// the previous R_e, so one or two iterations per frame suffice while tracking.
//
// Lumped mass: each node gets a quarter of the mass ρ·V of every element touching it.
// Configure allocates; update_rotations / add_forces / add_stiffness do not.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "host/fem/block_sparse_matrix.hpp"
#include "host/mesh/tet_mesh.hpp"

namespace imp::host::fem {

struct Material {
  double young_modulus_pa = 3000.0;
  double poisson_ratio = 0.3;  ///< in (−1, 0.5)
  double density_kg_m3 = 1000.0;
};

/// Lamé parameters of `m` [Pa]: λ = Eν/((1+ν)(1−2ν)), μ = E/(2(1+ν)).
[[nodiscard]] std::array<double, 2> lame_parameters(const Material& m);

class CorotationalModel {
 public:
  /// Precomputes element data for the rest mesh and the block pattern of its stiffness.
  /// Throws std::invalid_argument for a bad material or a mesh that fails validate(), or that
  /// has a node belonging to no tetrahedron.
  CorotationalModel(const TetMesh& rest, const Material& material);

  [[nodiscard]] std::size_t node_count() const { return rest_.size(); }
  [[nodiscard]] std::size_t tet_count() const { return tets_.size(); }
  [[nodiscard]] std::span<const Tet> tets() const { return tets_; }
  /// Rest positions at scale 1 [m, mesh frame].
  [[nodiscard]] std::span<const Vec3> rest_positions() const { return rest_; }
  [[nodiscard]] std::span<const double> lumped_mass_kg() const { return mass_; }
  [[nodiscard]] std::span<const Mat3> rotations() const { return rotation_; }
  /// A matrix with the pattern of the stiffness (copy it to get a work matrix).
  [[nodiscard]] const BlockSparseMatrix& pattern() const { return pattern_; }

  /// Scales the rest shape about the mesh-frame origin: X ↦ s·X (an actively growing object's
  /// natural shape; K_e scales by s, the lumped mass is kept). s = 1 initially; s > 0.
  /// @note allocation-free.
  void set_rest_scale(double s) { rest_scale_ = s; }
  [[nodiscard]] double rest_scale() const { return rest_scale_; }

  /// Sets every element rotation to the identity (linear elasticity, or a restart).
  void reset_rotations();
  /// Updates R_e from the current node positions x [m]: at most `max_iterations` of Müller's
  /// iteration per element, stopping when the update angle is below `tolerance_rad`.
  /// Returns the largest remaining update angle [rad]. @note allocation-free.
  double update_rotations(std::span<const Vec3> x, int max_iterations, double tolerance_rad);

  /// f += −Σ_e R_e K_e (R_eᵀ x_e − X_e) [N] (X_e and K_e at the rest scale). Uses the model's
  /// own scratch: not to be called from two threads at once on one model. @note allocation-free.
  void add_forces(std::span<const Vec3> x, std::span<Vec3> f) const;
  /// a += scale · Σ_e R_e K_e R_eᵀ, `a` having pattern(). @note allocation-free.
  void add_stiffness(BlockSparseMatrix& a, double scale) const;
  /// a_ii += scale · m_i I. @note allocation-free.
  void add_mass(BlockSparseMatrix& a, double scale) const;

  /// Shares update_rotations(), add_forces() and add_stiffness() with `ws`'s helpers (nullptr:
  /// the calling thread alone). Each sum is taken in the same order either way (element order
  /// per matrix block and per node), so the results are bit-identical. `ws` must outlive its use.
  void set_work_sharing(rt::WorkSharing* ws) { ws_ = ws; }

 private:
  std::vector<Vec3> rest_;
  std::vector<Tet> tets_;
  std::vector<Mat3> rest_shape_inverse_;         ///< [X1−X0, X2−X0, X3−X0]⁻¹ per element
  std::vector<std::array<Mat3, 16>> stiffness_;  ///< K_e blocks (i, j) at index 4i + j
  std::vector<std::array<int, 16>> slots_;       ///< pattern slot of block (i, j)
  std::vector<Mat3> rotation_;
  std::vector<double> mass_;
  BlockSparseMatrix pattern_;
  double rest_scale_ = 1.0;
  rt::WorkSharing* ws_ = nullptr;
  /// For each pattern slot, the element blocks it sums (e·16 + k), in element order.
  std::vector<int> slot_terms_start_, slot_terms_;
  /// For each node, the element corners it sums (e·4 + i), in element order.
  std::vector<int> node_terms_start_, node_terms_;
  std::vector<double> rotation_change_;     ///< update_rotations(): last update angle per element
  mutable std::vector<Vec3> corner_force_;  ///< add_forces(): R_e Σ_j K_ij u_j per corner (e·4 + i)
};

}  // namespace imp::host::fem
