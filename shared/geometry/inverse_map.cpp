#include "shared/geometry/inverse_map.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace imp::geo {

Vec3 closest_point_on_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p,
                               Vec3* bary) {
  // Voronoi-region classification (Ericson, Real-Time Collision Detection, 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  auto done = [&](double u, double v, double w) {
    if (bary) *bary = {u, v, w};
    return u * a + v * b + w * c;
  };
  if (d1 <= 0.0 && d2 <= 0.0) return done(1, 0, 0);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return done(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return done(1 - v, v, 0);
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return done(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return done(1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return done(0, 1 - w, w);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return done(1 - v - w, v, w);
}

namespace {

double distance_to_triangle(const PatchView& view, TriangleIndex k, const Vec3& x) {
  const Triangle& t = view.triangle(k);
  const auto& p = view.state->position;
  return (closest_point_on_triangle(p[t[0]], p[t[1]], p[t[2]], x) - x).squaredNorm();
}

// Nearest triangle to x. With a hint: descent from the hint over vertex fans — move to the
// nearest triangle sharing a vertex with the current one while that gets closer (bounded by
// kMaxInverseSearch evaluations); the distance to a smooth patch is unimodal near the surface,
// and a tool moving at tick rate stays within a triangle or two of the last answer. Without a
// hint: a scan of every triangle.
TriangleIndex nearest_triangle(const PatchView& view, const Vec3& x, TriangleIndex hint,
                               InverseMapWorkspace& ws, std::uint16_t& searched) {
  const auto n = static_cast<TriangleIndex>(view.topology->triangle_count);
  double best_d2 = std::numeric_limits<double>::infinity();
  TriangleIndex best = kNoTriangle;
  if (hint < 0 || hint >= n) {
    for (TriangleIndex k = 0; k < n; ++k) {
      const double d2 = distance_to_triangle(view, k, x);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = k;
      }
    }
    searched = static_cast<std::uint16_t>(std::min<TriangleIndex>(n, 65535));
    return best;
  }
  if (++ws.stamp == 0) {  // wrapped: clear the stamps once every 2^32 calls
    ws.visit_stamp.fill(0);
    ws.stamp = 1;
  }
  std::size_t evaluated = 1;
  best = hint;
  best_d2 = distance_to_triangle(view, hint, x);
  ws.visit_stamp[static_cast<std::size_t>(hint)] = ws.stamp;
  for (bool moved = true; moved && evaluated < kMaxInverseSearch;) {
    moved = false;
    const TriangleIndex centre = best;
    for (VertexIndex v : view.triangle(centre)) {
      for (std::uint32_t f = view.index->fan_begin[v]; f < view.index->fan_begin[v + 1u]; ++f) {
        const TriangleIndex k = view.index->fan[f];
        if (ws.visit_stamp[static_cast<std::size_t>(k)] == ws.stamp) continue;
        ws.visit_stamp[static_cast<std::size_t>(k)] = ws.stamp;
        ++evaluated;
        const double d2 = distance_to_triangle(view, k, x);
        if (d2 < best_d2) {
          best_d2 = d2;
          best = k;
          moved = true;
        }
      }
    }
  }
  searched = static_cast<std::uint16_t>(evaluated);
  return best;
}

struct NewtonResult {
  Vec3 bary;
  double d;
  double residual;
  bool converged;
};

// Solves Σ bᵢ pᵢ + d·n̂(b) = x for (b1, b2, d) on triangle k, b3 = 1 − b1 − b2.
NewtonResult solve_in_triangle(const PatchView& view, TriangleIndex k, const Vec3& x,
                               Vec3 b, double d) {
  const Triangle& t = view.triangle(k);
  const auto& p = view.state->position;
  const auto& nv = view.state->normal;
  const Vec3 e1 = p[t[0]] - p[t[2]], e2 = p[t[1]] - p[t[2]];
  const Vec3 f1 = nv[t[0]] - nv[t[2]], f2 = nv[t[1]] - nv[t[2]];
  const double scale = std::max({e1.norm(), e2.norm(), std::abs(d), 1e-6});
  NewtonResult r{b, d, std::numeric_limits<double>::infinity(), false};
  for (int it = 0; it < 30; ++it) {
    const Vec3 n = nv[t[2]] + r.bary[0] * f1 + r.bary[1] * f2;
    const double len = n.norm();
    if (!(len > 1e-9)) return r;
    const Vec3 nh = n / len;
    const Vec3 f = p[t[2]] + r.bary[0] * e1 + r.bary[1] * e2 + r.d * nh - x;
    r.residual = f.norm();
    if (r.residual <= 1e-15 * scale) {
      r.converged = true;
      return r;
    }
    // d n̂ / d b_j = (I − n̂ n̂ᵀ) f_j / |n|
    const Mat3 proj = (Mat3::Identity() - nh * nh.transpose()) / len;
    Mat3 jac;
    jac.col(0) = e1 + r.d * proj * f1;
    jac.col(1) = e2 + r.d * proj * f2;
    jac.col(2) = nh;
    const Eigen::PartialPivLU<Mat3> lu(jac);
    const Vec3 step = lu.solve(-f);
    if (!step.allFinite()) return r;
    r.bary[0] += step[0];
    r.bary[1] += step[1];
    r.bary[2] = 1.0 - r.bary[0] - r.bary[1];
    r.d += step[2];
    if (step.head<2>().norm() < 1e-15 && std::abs(step[2]) < 1e-15 * scale) {
      r.converged = true;
    }
  }
  const Vec3 n = (nv[t[2]] + r.bary[0] * f1 + r.bary[1] * f2).normalized();
  r.residual = (p[t[2]] + r.bary[0] * e1 + r.bary[1] * e2 + r.d * n - x).norm();
  r.converged = r.converged || r.residual <= 1e-12 * scale;
  return r;
}

}  // namespace

InverseResult invert_surface_point(const PatchView& view, const Vec3& x, TriangleIndex hint,
                                   InverseMapWorkspace& ws) {
  InverseResult out;
  if (!x.allFinite() || view.topology->triangle_count == 0) return out;
  TriangleIndex k = nearest_triangle(view, x, hint, ws, out.triangles_searched);
  if (k == kNoTriangle) return out;

  const Triangle& t0 = view.triangle(k);
  const auto& p = view.state->position;
  Vec3 b;
  const Vec3 foot = closest_point_on_triangle(p[t0[0]], p[t0[1]], p[t0[2]], x, &b);
  double d = (x - foot).dot(shaded_normal(view, k, b));

  // Newton in the nearest triangle; if the solution lies across an edge, continue next door.
  constexpr int kMaxMoves = 8;
  NewtonResult r{b, d, 0.0, false};
  for (int move = 0; move <= kMaxMoves; ++move) {
    r = solve_in_triangle(view, k, x, b, d);
    if (!r.converged) break;
    int worst = 0;
    if (r.bary[1] < r.bary[worst]) worst = 1;
    if (r.bary[2] < r.bary[worst]) worst = 2;
    if (r.bary[worst] >= -1e-9) break;
    const TriangleIndex next =
        view.index->neighbor[static_cast<std::size_t>(k)][static_cast<std::size_t>(worst)];
    if (next == kNoTriangle || move == kMaxMoves) break;  // beyond the rim: keep the extrapolation
    k = next;
    const Triangle& tn = view.triangle(k);
    const Vec3 fn = closest_point_on_triangle(p[tn[0]], p[tn[1]], p[tn[2]], x, &b);
    d = (x - fn).dot(shaded_normal(view, k, b));
  }
  if (!r.converged) return out;
  out.ok = true;
  out.triangle = k;
  out.bary = r.bary;
  out.offset_m = r.d;
  out.residual_m = r.residual;
  out.inside = r.bary.minCoeff() >= -1e-9;
  out.uv_scs = canonical_point(view, Space::kScs, k, r.bary);
  out.uv_dcs = canonical_point(view, Space::kDcs, k, r.bary);
  return out;
}

}  // namespace imp::geo
