// Preconditioned conjugate gradients on a BlockSparseMatrix, with per-node constraint filters
// (Baraff & Witkin's "modified PCG"): each node's unknown is restricted to the range of a 3×3
// projector S_i — identity for a free node, zero for a fixed one, I − n nᵀ for a node sliding
// on a plane of normal n. Block-Jacobi preconditioner. Warm start: x holds the initial guess.
//
// Workspace sized at construction; solve() neither allocates nor throws.
#pragma once

#include <span>
#include <vector>

#include "host/fem/block_sparse_matrix.hpp"

namespace imp::host::fem {

struct CgSettings {
  int max_iterations = 60;
  double relative_tolerance = 1e-6;  ///< stop when |S r| ≤ tol · |S b|
};

struct CgResult {
  int iterations = 0;
  double relative_residual = 0.0;
  bool converged = false;
};

class PcgSolver {
 public:
  explicit PcgSolver(std::size_t node_count = 0);
  void resize(std::size_t node_count);

  /// Solves S A S x = S b for x in the range of S. `filter` has one projector per node, or is
  /// empty for no constraints. On entry x is the initial guess (projected first).
  /// Preconditions: A symmetric, S A S positive definite on the range of S; sizes match.
  /// @note allocation-free.
  CgResult solve(const BlockSparseMatrix& a, std::span<const Vec3> b, std::span<Vec3> x,
                 std::span<const Mat3> filter, const CgSettings& settings);

  /// Shares the matrix-vector products with `ws`'s helpers (nullptr: this thread alone); the
  /// vector updates and dot products stay on the caller, so the iterates are bit-identical.
  void set_work_sharing(rt::WorkSharing* ws) { ws_ = ws; }

 private:
  rt::WorkSharing* ws_ = nullptr;
  std::vector<Vec3> r_, d_, q_, s_;
  std::vector<Mat3> precond_;
};

}  // namespace imp::host::fem
