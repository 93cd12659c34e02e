// A uniform spatial hash of 3-D points for fixed-radius neighbour queries (the tracker's
// correspondence search). Cells of edge `cell_m` hash into a power-of-two bucket table; a query
// visits the 27 cells around the query point, so it finds every point within cell_m of it (and
// possibly points of colliding cells, which the caller's distance test removes).
//
// build() reuses its buffers: it allocates only when the point count exceeds every earlier one.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace imp::host::tracking {

class HashGrid {
 public:
  /// Indexes `points[i]` for every i with `include(i)` true. Precondition: cell_m > 0, points
  /// finite.
  template <class Include>
  void build(std::span<const Eigen::Vector3d> points, double cell_m, Include&& include) {
    inv_cell_ = 1.0 / cell_m;
    std::size_t n = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
      n += include(i) ? 1u : 0u;
    std::size_t buckets = 64;
    while (buckets < 2 * n)
      buckets *= 2;
    mask_ = buckets - 1;
    start_.assign(buckets + 1, 0);
    key_.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!include(i)) {
        key_[i] = kNone;
        continue;
      }
      key_[i] = bucket(cell_of(points[i]));
      ++start_[key_[i] + 1];
    }
    for (std::size_t b = 0; b < buckets; ++b)
      start_[b + 1] += start_[b];
    entries_.resize(n);
    fill_.assign(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (key_[i] != kNone) entries_[fill_[key_[i]]++] = static_cast<std::uint32_t>(i);
    }
  }

  /// Calls visit(i) for the indexed points in the 27 cells around q (each bucket once).
  template <class Visit>
  void for_each_near(const Eigen::Vector3d& q, Visit&& visit) const {
    if (entries_.empty()) return;
    const Cell c = cell_of(q);
    std::size_t seen[27];
    int seen_count = 0;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const std::size_t b = bucket({c.x + dx, c.y + dy, c.z + dz});
          bool repeated = false;
          for (int s = 0; s < seen_count; ++s)
            repeated = repeated || seen[s] == b;
          if (repeated) continue;
          seen[seen_count++] = b;
          for (std::size_t e = start_[b]; e < start_[b + 1]; ++e)
            visit(entries_[e]);
        }
      }
    }
  }

  [[nodiscard]] std::size_t size() const { return entries_.size(); }

 private:
  struct Cell {
    std::int64_t x, y, z;
  };
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  [[nodiscard]] Cell cell_of(const Eigen::Vector3d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() * inv_cell_)),
            static_cast<std::int64_t>(std::floor(p.y() * inv_cell_)),
            static_cast<std::int64_t>(std::floor(p.z() * inv_cell_))};
  }
  [[nodiscard]] std::size_t bucket(const Cell& c) const {
    const auto h = static_cast<std::uint64_t>(c.x) * 73856093ULL ^
                   static_cast<std::uint64_t>(c.y) * 19349663ULL ^
                   static_cast<std::uint64_t>(c.z) * 83492791ULL;
    return static_cast<std::size_t>(h) & mask_;
  }

  double inv_cell_ = 1.0;
  std::size_t mask_ = 0;
  std::vector<std::size_t> start_;
  std::vector<std::size_t> fill_;
  std::vector<std::size_t> key_;
  std::vector<std::uint32_t> entries_;
};

}  // namespace imp::host::tracking
