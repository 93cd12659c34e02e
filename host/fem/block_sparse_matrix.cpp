#include "host/fem/block_sparse_matrix.hpp"

#include <algorithm>

#include "shared/rt/work_sharing.hpp"

namespace imp::host::fem {

BlockSparseMatrix::BlockSparseMatrix(std::size_t node_count, std::span<const Tet> tets) {
  std::vector<std::vector<int>> adjacency(node_count);
  for (std::size_t i = 0; i < node_count; ++i) adjacency[i].push_back(static_cast<int>(i));
  for (const Tet& t : tets) {
    for (int a : t) {
      for (int b : t) {
        if (a != b) adjacency[static_cast<std::size_t>(a)].push_back(b);
      }
    }
  }
  row_start_.assign(node_count + 1, 0);
  for (std::size_t i = 0; i < node_count; ++i) {
    auto& row = adjacency[i];
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    row_start_[i + 1] = row_start_[i] + static_cast<int>(row.size());
  }
  col_.reserve(static_cast<std::size_t>(row_start_.back()));
  diag_.resize(node_count);
  for (std::size_t i = 0; i < node_count; ++i) {
    for (int c : adjacency[i]) {
      if (c == static_cast<int>(i)) diag_[i] = static_cast<int>(col_.size());
      col_.push_back(c);
    }
  }
  blocks_.assign(col_.size(), Mat3::Zero());
}

int BlockSparseMatrix::slot(int i, int j) const {
  const auto first = col_.begin() + row_start_[static_cast<std::size_t>(i)];
  const auto last = col_.begin() + row_start_[static_cast<std::size_t>(i) + 1];
  const auto it = std::lower_bound(first, last, j);
  if (it == last || *it != j) return -1;
  return static_cast<int>(it - col_.begin());
}

void BlockSparseMatrix::set_zero() {
  for (auto& b : blocks_) b.setZero();
}

void BlockSparseMatrix::multiply(std::span<const Vec3> x, std::span<Vec3> y,
                                 rt::WorkSharing* ws) const {
  const auto rows = [&](std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i) {
      Vec3 sum = Vec3::Zero();
      const auto end = static_cast<std::size_t>(row_start_[i + 1]);
      for (auto s = static_cast<std::size_t>(row_start_[i]); s < end; ++s) {
        sum.noalias() += blocks_[s] * x[static_cast<std::size_t>(col_[s])];
      }
      y[i] = sum;
    }
  };
  rt::for_each_shared(ws, diag_.size(), kRowsPerChunk, rows);
}

}  // namespace imp::host::fem
