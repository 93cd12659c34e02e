#include "shared/geometry/mesh_model.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace imp::geo {

std::string_view to_string(MeshError e) {
  switch (e) {
    case MeshError::kOk: return "ok";
    case MeshError::kVertexCountOutOfRange: return "vertex count out of range";
    case MeshError::kTriangleCountOutOfRange: return "triangle count out of range";
    case MeshError::kSeedOutOfRange: return "seed vertex out of range";
    case MeshError::kIndexOutOfRange: return "triangle vertex index out of range";
    case MeshError::kRepeatedIndex: return "triangle uses a vertex twice";
    case MeshError::kUnusedVertex: return "vertex used by no triangle";
    case MeshError::kNonManifoldEdge: return "edge shared by more than two triangles";
    case MeshError::kNonFinite: return "non-finite value";
    case MeshError::kDegenerateScs: return "degenerate triangle in SCS";
    case MeshError::kFoldedScs: return "clockwise (folded) triangle in SCS";
    case MeshError::kBadTangent: return "principal tangent is not a unit vector";
    case MeshError::kCountMismatch: return "state and topology vertex counts differ";
    case MeshError::kDegeneratePhysical: return "degenerate triangle in physical space";
    case MeshError::kDegenerateDcs: return "degenerate triangle in DCS";
    case MeshError::kFoldedDcs: return "clockwise (folded) triangle in DCS";
    case MeshError::kBadNormal: return "vertex normal is not a unit vector";
  }
  return "unknown mesh error";
}

namespace {

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
bool finite(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

// Signed area of a 2-D triangle relative to its longest edge squared; NaN-free for finite input.
double relative_signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 ab = b - a;
  const Vec2 ac = c - a;
  const double area = 0.5 * (ab.x() * ac.y() - ab.y() * ac.x());
  const double longest = std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  return longest > 0.0 ? area / longest : 0.0;
}

double relative_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double area = 0.5 * (b - a).cross(c - a).norm();
  const double longest =
      std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
  return longest > 0.0 ? area / longest : 0.0;
}

constexpr double kUnitTolerance = 1e-6;

}  // namespace

Validation validate_topology(const PatchTopology& t) {
  if (t.vertex_count < 3 || t.vertex_count > kMaxVertices) {
    return {MeshError::kVertexCountOutOfRange, t.vertex_count};
  }
  if (t.triangle_count < 1 || t.triangle_count > kMaxTriangles) {
    return {MeshError::kTriangleCountOutOfRange, t.triangle_count};
  }
  if (t.seed_vertex >= t.vertex_count) return {MeshError::kSeedOutOfRange, t.seed_vertex};
  for (std::uint32_t v = 0; v < t.vertex_count; ++v) {
    if (!finite(t.uv_scs[v])) return {MeshError::kNonFinite, v};
  }
  // Edge multiplicity by sorting the (min, max) vertex pairs of every triangle edge.
  std::vector<std::uint32_t> edges;
  edges.reserve(3u * t.triangle_count);
  std::vector<std::uint8_t> used(t.vertex_count, 0);
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    const Triangle& tri = t.triangles[k];
    for (int i = 0; i < 3; ++i) {
      if (tri[static_cast<std::size_t>(i)] >= t.vertex_count) return {MeshError::kIndexOutOfRange, k};
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      return {MeshError::kRepeatedIndex, k};
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = tri[static_cast<std::size_t>(i)];
      const std::uint32_t b = tri[static_cast<std::size_t>((i + 1) % 3)];
      used[a] = 1;
      edges.push_back(std::min(a, b) << 16 | std::max(a, b));
    }
    const double rel = relative_signed_area(t.uv_scs[tri[0]], t.uv_scs[tri[1]], t.uv_scs[tri[2]]);
    if (std::abs(rel) < kMinRelativeArea) return {MeshError::kDegenerateScs, k};
    if (rel < 0.0) return {MeshError::kFoldedScs, k};
    const Vec2& tangent = t.principal_tangent_scs[k];
    if (!finite(tangent)) return {MeshError::kNonFinite, k};
    if (std::abs(tangent.norm() - 1.0) > kUnitTolerance) return {MeshError::kBadTangent, k};
  }
  for (std::uint32_t v = 0; v < t.vertex_count; ++v) {
    if (!used[v]) return {MeshError::kUnusedVertex, v};
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i + 2 < edges.size(); ++i) {
    if (edges[i] == edges[i + 2]) return {MeshError::kNonManifoldEdge, edges[i] >> 16};
  }
  return {};
}

Validation validate_state(const PatchTopology& t, const PatchState& s) {
  if (s.vertex_count != t.vertex_count) return {MeshError::kCountMismatch, s.vertex_count};
  for (std::uint32_t v = 0; v < s.vertex_count; ++v) {
    if (!finite(s.position[v]) || !finite(s.normal[v]) || !finite(s.uv_dcs[v])) {
      return {MeshError::kNonFinite, v};
    }
    if (std::abs(s.normal[v].norm() - 1.0) > kUnitTolerance) return {MeshError::kBadNormal, v};
  }
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    const Triangle& tri = t.triangles[k];
    if (relative_area(s.position[tri[0]], s.position[tri[1]], s.position[tri[2]]) <
        kMinRelativeArea) {
      return {MeshError::kDegeneratePhysical, k};
    }
    const double rel = relative_signed_area(s.uv_dcs[tri[0]], s.uv_dcs[tri[1]], s.uv_dcs[tri[2]]);
    if (std::abs(rel) < kMinRelativeArea) return {MeshError::kDegenerateDcs, k};
    if (rel < 0.0) return {MeshError::kFoldedDcs, k};
  }
  return {};
}

}  // namespace imp::geo
