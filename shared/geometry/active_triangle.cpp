#include "shared/geometry/active_triangle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imp::geo {

Vec3 barycentric(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& p) {
  // T = [a − c, b − c]; T⁻¹ = adj(T) / det(T).
  const double t00 = a.x() - c.x(), t01 = b.x() - c.x();
  const double t10 = a.y() - c.y(), t11 = b.y() - c.y();
  const double det = t00 * t11 - t01 * t10;
  const double dx = p.x() - c.x(), dy = p.y() - c.y();
  const double b1 = (t11 * dx - t01 * dy) / det;
  const double b2 = (-t10 * dx + t00 * dy) / det;
  return {b1, b2, 1.0 - b1 - b2};
}

namespace {

Vec3 bary_in(const CanonicalMesh& m, TriangleIndex k, const Vec2& p) {
  const Triangle& t = m.topology->triangles[static_cast<std::size_t>(k)];
  return barycentric(m.uv[t[0]], m.uv[t[1]], m.uv[t[2]], p);
}

bool contains(const Vec3& b) { return b.minCoeff() >= -kBaryTolerance; }

// Coordinates below this are checked for a tie: far above rounding (1e-15), far below anything
// geometric, so a neighbour that contains p within kBaryTolerance is never missed.
constexpr double kTieSearch = 1e-9;

Vec3 clean(const Vec3& b) {
  Vec3 c = b.cwiseMax(0.0);
  return c / c.sum();
}

// Among the triangles that contain p, the smallest index. `found` contains p; only triangles
// sharing an edge or vertex with it can also contain p, and only when p is within tolerance of
// that edge or vertex.
Location resolve_tie(const CanonicalMesh& m, const Vec2& p, TriangleIndex found, Vec3 b,
                     LookupPath path, int steps) {
  TriangleIndex best = found;
  Vec3 best_b = b;
  const auto consider = [&](TriangleIndex k) {
    if (k == kNoTriangle || k >= best) return;
    const Vec3 bk = bary_in(m, k, p);
    if (contains(bk)) {
      best = k;
      best_b = bk;
    }
  };
  const Triangle& tri = m.topology->triangles[static_cast<std::size_t>(found)];
  for (int i = 0; i < 3; ++i) {
    if (b[i] > kTieSearch) continue;
    // p is on (or within tolerance of) the edge opposite vertex i: its neighbour may contain p,
    // and near the edge's end vertices every triangle of their fans may too.
    consider(m.index->neighbor[static_cast<std::size_t>(found)][static_cast<std::size_t>(i)]);
    for (int j = 1; j <= 2; ++j) {
      const VertexIndex v = tri[static_cast<std::size_t>((i + j) % 3)];
      const int other = (i + 3 - j) % 3;  // the third vertex
      if (b[other] > kTieSearch) continue;  // not at vertex v
      for (std::uint32_t f = m.index->fan_begin[v]; f < m.index->fan_begin[v + 1u]; ++f) {
        consider(m.index->fan[f]);
      }
    }
  }
  Location loc;
  loc.triangle = best;
  loc.bary = clean(best_b);
  loc.point = p;
  loc.inside = true;
  loc.path = path;
  loc.walk_steps = static_cast<std::uint8_t>(steps);
  return loc;
}

Vec2 closest_on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + s * ab;
}

Location clamp_to_boundary(const CanonicalMesh& m, const Vec2& p) {
  double best_d2 = std::numeric_limits<double>::infinity();
  TriangleIndex best_t = kNoTriangle;
  Vec2 best_q = p;
  for (std::uint32_t e = 0; e < m.index->boundary_count; ++e) {
    const BoundaryEdge& edge = m.index->boundary[e];
    const Triangle& tri = m.topology->triangles[edge.triangle];
    const Vec2& a = m.uv[tri[(edge.opposite + 1u) % 3u]];
    const Vec2& b = m.uv[tri[(edge.opposite + 2u) % 3u]];
    const Vec2 q = closest_on_segment(a, b, p);
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2 || (d2 == best_d2 && edge.triangle < best_t)) {
      best_d2 = d2;
      best_t = edge.triangle;
      best_q = q;
    }
  }
  Location loc;
  loc.inside = false;
  loc.path = LookupPath::kClamped;
  loc.point = best_q;
  loc.triangle = best_t;
  if (best_t != kNoTriangle) loc.bary = clean(bary_in(m, best_t, best_q));
  return loc;
}

}  // namespace

Location locate(const CanonicalMesh& m, const Vec2& p, TriangleIndex hint) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
    Location loc;  // kNoTriangle: the caller treats a non-finite path point as a fault
    loc.path = LookupPath::kClamped;
    return loc;
  }
  const auto n = static_cast<TriangleIndex>(m.topology->triangle_count);
  // 1. Walk from the hint, stepping across the edge with the most negative coordinate.
  if (hint >= 0 && hint < n) {
    TriangleIndex k = hint;
    for (int step = 0; step < kMaxWalkSteps; ++step) {
      const Vec3 b = bary_in(m, k, p);
      int worst = 0;
      if (b[1] < b[worst]) worst = 1;
      if (b[2] < b[worst]) worst = 2;
      if (b[worst] >= -kBaryTolerance) return resolve_tie(m, p, k, b, LookupPath::kWalk, step);
      const TriangleIndex next =
          m.index->neighbor[static_cast<std::size_t>(k)][static_cast<std::size_t>(worst)];
      if (next == kNoTriangle) break;  // at the boundary: outside, or a concave boundary
      k = next;
    }
  }
  // 2. The grid: every triangle containing p is listed in p's cell.
  const TriangleGrid& g = *m.grid;
  const double cx = std::floor((p.x() - g.origin.x()) * g.inv_cell_size);
  const double cy = std::floor((p.y() - g.origin.y()) * g.inv_cell_size);
  if (cx >= 0.0 && cy >= 0.0 && cx < static_cast<double>(g.nx) && cy < static_cast<double>(g.ny)) {
    const auto c = static_cast<std::uint32_t>(cy) * g.nx + static_cast<std::uint32_t>(cx);
    TriangleIndex best = kNoTriangle;
    Vec3 best_b = Vec3::Zero();
    for (std::uint32_t r = g.cell_begin[c]; r < g.cell_begin[c + 1]; ++r) {
      const TriangleIndex k = g.refs[r];
      if (best != kNoTriangle && k >= best) continue;
      const Vec3 b = bary_in(m, k, p);
      if (contains(b)) {
        best = k;
        best_b = b;
      }
    }
    if (best != kNoTriangle) return resolve_tie(m, p, best, best_b, LookupPath::kGrid, 0);
  }
  // 3. Outside the patch.
  return clamp_to_boundary(m, p);
}

Location locate_brute_force(const CanonicalMesh& m, const Vec2& p) {
  for (std::uint32_t k = 0; k < m.topology->triangle_count; ++k) {
    const Vec3 b = bary_in(m, static_cast<TriangleIndex>(k), p);
    if (contains(b)) {
      Location loc;
      loc.triangle = static_cast<TriangleIndex>(k);
      loc.bary = clean(b);
      loc.point = p;
      loc.inside = true;
      loc.path = LookupPath::kGrid;
      return loc;
    }
  }
  return clamp_to_boundary(m, p);
}

}  // namespace imp::geo
