// A symmetric matrix of 3×3 blocks on the node graph of a tetrahedral mesh (block CSR, both
// triangles stored): the stiffness, mass and system matrices of the FEM tracker.
//
// The pattern is built once (configuration, allocates); afterwards set_zero(), block() and
// multiply() neither allocate nor throw.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "host/mesh/tet_mesh.hpp"

namespace imp::rt {
class WorkSharing;  // shared/rt/work_sharing.hpp: only the .cpp files that share loops need it
}  // namespace imp::rt

namespace imp::host::fem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

class BlockSparseMatrix {
 public:
  BlockSparseMatrix() = default;
  /// Pattern: a block (i, j) for every pair of nodes sharing a tetrahedron (and every (i, i)).
  /// Precondition: tet indices in [0, node_count).
  BlockSparseMatrix(std::size_t node_count, std::span<const Tet> tets);

  [[nodiscard]] std::size_t block_rows() const { return diag_.size(); }
  [[nodiscard]] std::size_t block_count() const { return blocks_.size(); }
  /// Slot of block (i, j), or −1 if it is not in the pattern (binary search; setup use).
  [[nodiscard]] int slot(int i, int j) const;
  [[nodiscard]] int diagonal_slot(std::size_t i) const { return diag_[i]; }

  void set_zero();
  Mat3& block(int slot) { return blocks_[static_cast<std::size_t>(slot)]; }
  [[nodiscard]] const Mat3& block(int slot) const { return blocks_[static_cast<std::size_t>(slot)]; }
  [[nodiscard]] const Mat3& diagonal(std::size_t i) const { return block(diag_[i]); }

  /// y = A x, rows shared with `ws`'s helpers when given (each row's sum in the same order:
  /// the result does not depend on it). @note allocation-free.
  void multiply(std::span<const Vec3> x, std::span<Vec3> y, rt::WorkSharing* ws = nullptr) const;

  /// Row i's slots are [row_start(i), row_start(i + 1)); column(slot) is the block column.
  [[nodiscard]] int row_start(std::size_t i) const { return row_start_[i]; }
  [[nodiscard]] int column(int slot) const { return col_[static_cast<std::size_t>(slot)]; }

 private:
  static constexpr std::size_t kRowsPerChunk = 128;  ///< rows per shared chunk of multiply()
  std::vector<int> row_start_;
  std::vector<int> col_;
  std::vector<int> diag_;
  std::vector<Mat3> blocks_;
};

}  // namespace imp::host::fem
