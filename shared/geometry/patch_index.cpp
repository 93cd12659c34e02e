#include "shared/geometry/patch_index.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace imp::geo {
namespace {

struct EdgeRef {
  std::uint32_t key;       // (min vertex << 16) | max vertex
  std::uint16_t triangle;
  std::uint8_t opposite;   // local index of the vertex opposite the edge
};

}  // namespace

IndexError build_patch_index(const PatchTopology& t, PatchIndex& index) {
  index.vertex_count = t.vertex_count;
  index.triangle_count = t.triangle_count;

  std::vector<EdgeRef> edges;
  edges.reserve(3u * t.triangle_count);
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    const Triangle& tri = t.triangles[k];
    index.neighbor[k] = {kNoTriangle, kNoTriangle, kNoTriangle};
    for (std::uint8_t i = 0; i < 3; ++i) {
      const std::uint32_t a = tri[(i + 1u) % 3u];
      const std::uint32_t b = tri[(i + 2u) % 3u];
      edges.push_back({std::min(a, b) << 16 | std::max(a, b), static_cast<std::uint16_t>(k), i});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const EdgeRef& x, const EdgeRef& y) {
    return x.key != y.key ? x.key < y.key : x.triangle < y.triangle;
  });
  index.boundary_count = 0;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i > 2) return IndexError::kNonManifold;
    if (j - i == 2) {
      index.neighbor[edges[i].triangle][edges[i].opposite] = edges[i + 1].triangle;
      index.neighbor[edges[i + 1].triangle][edges[i + 1].opposite] = edges[i].triangle;
    } else {
      if (index.boundary_count >= kMaxBoundaryEdges) return IndexError::kTooManyBoundaryEdges;
      index.boundary[index.boundary_count++] = {edges[i].triangle, edges[i].opposite};
    }
    i = j;
  }

  // Vertex fans in CSR form, triangles in increasing index order.
  std::fill(index.fan_begin.begin(), index.fan_begin.begin() + t.vertex_count + 1, 0u);
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    for (VertexIndex v : t.triangles[k]) ++index.fan_begin[v + 1u];
  }
  for (std::uint32_t v = 0; v < t.vertex_count; ++v) index.fan_begin[v + 1] += index.fan_begin[v];
  std::vector<std::uint32_t> fill(index.fan_begin.begin(), index.fan_begin.begin() + t.vertex_count);
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    for (VertexIndex v : t.triangles[k]) index.fan[fill[v]++] = static_cast<std::uint16_t>(k);
  }

  return build_triangle_grid(t, t.uv_scs.data(), index.scs_grid);
}

IndexError build_triangle_grid(const PatchTopology& t, const Vec2* uv, TriangleGrid& grid) {
  grid.reset();
  if (t.triangle_count == 0) return IndexError::kOk;
  Vec2 lo = uv[t.triangles[0][0]];
  Vec2 hi = lo;
  double mean_extent = 0.0;
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    Vec2 tlo = uv[t.triangles[k][0]];
    Vec2 thi = tlo;
    for (VertexIndex v : t.triangles[k]) {
      tlo = tlo.cwiseMin(uv[v]);
      thi = thi.cwiseMax(uv[v]);
    }
    lo = lo.cwiseMin(tlo);
    hi = hi.cwiseMax(thi);
    mean_extent += (thi - tlo).maxCoeff();
  }
  mean_extent /= static_cast<double>(t.triangle_count);
  const Vec2 size = (hi - lo).cwiseMax(Vec2::Constant(1e-12));
  // Margin so that a point within rounding distance of a triangle lies in a listed cell.
  const double margin = 1e-9 * size.maxCoeff();
  lo -= Vec2::Constant(margin);
  hi += Vec2::Constant(margin);

  // Start with cells about the mean triangle extent (a few triangles listed per cell), coarsen
  // until everything fits the capacities.
  double cell = std::max(mean_extent, size.maxCoeff() / 128.0);
  for (int attempt = 0; attempt < 32; ++attempt, cell *= 1.5) {
    const double nxd = std::ceil((hi.x() - lo.x()) / cell);
    const double nyd = std::ceil((hi.y() - lo.y()) / cell);
    if (nxd * nyd > static_cast<double>(kMaxGridCells)) continue;
    grid.nx = static_cast<std::uint32_t>(std::max(1.0, nxd));
    grid.ny = static_cast<std::uint32_t>(std::max(1.0, nyd));
    grid.origin = lo;
    grid.inv_cell_size = 1.0 / cell;
    const std::uint32_t cells = grid.nx * grid.ny;
    std::fill(grid.cell_begin.begin(), grid.cell_begin.begin() + cells + 1, 0u);

    auto cell_range = [&](std::uint32_t k, std::uint32_t& x0, std::uint32_t& x1, std::uint32_t& y0,
                          std::uint32_t& y1) {
      Vec2 tlo = uv[t.triangles[k][0]];
      Vec2 thi = tlo;
      for (VertexIndex v : t.triangles[k]) {
        tlo = tlo.cwiseMin(uv[v]);
        thi = thi.cwiseMax(uv[v]);
      }
      const auto to_cell = [&](double x, double o, std::uint32_t n) {
        const double c = std::floor((x - o) * grid.inv_cell_size);
        return static_cast<std::uint32_t>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
      };
      x0 = to_cell(tlo.x() - margin, grid.origin.x(), grid.nx);
      x1 = to_cell(thi.x() + margin, grid.origin.x(), grid.nx);
      y0 = to_cell(tlo.y() - margin, grid.origin.y(), grid.ny);
      y1 = to_cell(thi.y() + margin, grid.origin.y(), grid.ny);
    };

    std::size_t total = 0;
    for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
      std::uint32_t x0, x1, y0, y1;
      cell_range(k, x0, x1, y0, y1);
      total += static_cast<std::size_t>(x1 - x0 + 1) * (y1 - y0 + 1);
      for (std::uint32_t y = y0; y <= y1; ++y) {
        for (std::uint32_t x = x0; x <= x1; ++x) ++grid.cell_begin[y * grid.nx + x + 1];
      }
    }
    if (total > kMaxGridRefs) continue;
    for (std::uint32_t c = 0; c < cells; ++c) grid.cell_begin[c + 1] += grid.cell_begin[c];
    grid.ref_count = static_cast<std::uint32_t>(total);
    // Fill pass: cell_begin[c] is advanced while filling, then shifted back.
    for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
      std::uint32_t x0, x1, y0, y1;
      cell_range(k, x0, x1, y0, y1);
      for (std::uint32_t y = y0; y <= y1; ++y) {
        for (std::uint32_t x = x0; x <= x1; ++x) {
          grid.refs[grid.cell_begin[y * grid.nx + x]++] = static_cast<std::uint16_t>(k);
        }
      }
    }
    for (std::uint32_t c = cells; c > 0; --c) grid.cell_begin[c] = grid.cell_begin[c - 1];
    grid.cell_begin[0] = 0;
    return IndexError::kOk;
  }
  grid.reset();
  return IndexError::kGridOverflow;
}

}  // namespace imp::geo
