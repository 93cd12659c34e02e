#include "shared/geometry/surface_map.hpp"

#include <cmath>

namespace imp::geo {

Vec3 surface_position(const PatchView& v, TriangleIndex k, const Vec3& b) {
  const Triangle& t = v.triangle(k);
  const auto& p = v.state->position;
  return b[0] * p[t[0]] + b[1] * p[t[1]] + b[2] * p[t[2]];
}

namespace {

constexpr double kPhongShape = 0.5;  // cancels the sagitta to second order (see the header)

// Σ bᵢ nᵢ of triangle k, not normalised (shaded_normal and its rate).
Vec3 normal_blend(const PatchView& v, TriangleIndex k, const Vec3& b) {
  const Triangle& t = v.triangle(k);
  const auto& n = v.state->normal;
  return b[0] * n[t[0]] + b[1] * n[t[1]] + b[2] * n[t[2]];
}

}  // namespace

Vec3 curved_surface_position(const PatchView& v, TriangleIndex k, const Vec3& b) {
  const Triangle& t = v.triangle(k);
  const auto& p = v.state->position;
  const auto& n = v.state->normal;
  const Vec3 flat = surface_position(v, k, b);
  // Σ bᵢ πᵢ(flat) − flat = −Σ bᵢ ((flat − pᵢ)·nᵢ) nᵢ.
  Vec3 lift = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const auto vi = t[static_cast<std::size_t>(i)];
    lift -= b[i] * (flat - p[vi]).dot(n[vi]) * n[vi];
  }
  return flat + kPhongShape * lift;
}

Vec3 curved_surface_rate(const PatchView& v, TriangleIndex k, const Vec3& b, const Vec3& b_rate) {
  const Triangle& t = v.triangle(k);
  const auto& p = v.state->position;
  const auto& n = v.state->normal;
  const Vec3 flat = surface_position(v, k, b);
  const Vec3 d_flat = surface_vector(v, k, b_rate);
  Vec3 d_lift = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const auto vi = t[static_cast<std::size_t>(i)];
    d_lift -= (b_rate[i] * (flat - p[vi]).dot(n[vi]) + b[i] * d_flat.dot(n[vi])) * n[vi];
  }
  return d_flat + kPhongShape * d_lift;
}

Vec3 face_normal(const PatchView& v, TriangleIndex k) {
  const Triangle& t = v.triangle(k);
  const auto& p = v.state->position;
  return (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalized();
}

Vec3 shaded_normal(const PatchView& v, TriangleIndex k, const Vec3& b) {
  const Vec3 blend = normal_blend(v, k, b);
  const double len = blend.norm();
  if (len < 1e-9) return face_normal(v, k);
  return blend / len;
}

Vec3 shaded_normal_rate(const PatchView& v, TriangleIndex k, const Vec3& b, const Vec3& b_rate) {
  const Vec3 blend = normal_blend(v, k, b);
  const double len = blend.norm();
  if (len < 1e-9) return Vec3::Zero();
  const Vec3 unit = blend / len;
  const Vec3 blend_rate = normal_blend(v, k, b_rate);
  return (blend_rate - unit.dot(blend_rate) * unit) / len;
}

Vec3 barycentric_rate(const PatchView& v, Space space, TriangleIndex k, const Vec2& rate) {
  const Triangle& t = v.triangle(k);
  const Vec2* uv = v.uv(space);
  const Vec2 c1 = uv[t[0]] - uv[t[2]];
  const Vec2 c2 = uv[t[1]] - uv[t[2]];
  const double det = c1.x() * c2.y() - c2.x() * c1.y();
  const double a1 = (c2.y() * rate.x() - c2.x() * rate.y()) / det;
  const double a2 = (-c1.y() * rate.x() + c1.x() * rate.y()) / det;
  return {a1, a2, -a1 - a2};
}

Vec3 surface_vector(const PatchView& v, TriangleIndex k, const Vec3& b_rate) {
  const Triangle& t = v.triangle(k);
  const auto& p = v.state->position;
  return b_rate[0] * (p[t[0]] - p[t[2]]) + b_rate[1] * (p[t[1]] - p[t[2]]);
}

Vec2 canonical_point(const PatchView& v, Space space, TriangleIndex k, const Vec3& b) {
  const Triangle& t = v.triangle(k);
  const Vec2* uv = v.uv(space);
  return b[0] * uv[t[0]] + b[1] * uv[t[1]] + b[2] * uv[t[2]];
}

PlaneProjection project_onto_triangle(const PatchView& v, TriangleIndex k, const Vec3& r) {
  const Triangle& t = v.triangle(k);
  const auto& p = v.state->position;
  const Vec3 e1 = p[t[0]] - p[t[2]];
  const Vec3 e2 = p[t[1]] - p[t[2]];
  const Vec3 d = r - p[t[2]];
  // Normal equations of min |b1 e1 + b2 e2 − d|: the foot point's barycentrics.
  const double a11 = e1.dot(e1), a12 = e1.dot(e2), a22 = e2.dot(e2);
  const double r1 = e1.dot(d), r2 = e2.dot(d);
  const double det = a11 * a22 - a12 * a12;
  const double b1 = (a22 * r1 - a12 * r2) / det;
  const double b2 = (a11 * r2 - a12 * r1) / det;
  PlaneProjection out;
  out.bary = {b1, b2, 1.0 - b1 - b2};
  out.foot = p[t[2]] + b1 * e1 + b2 * e2;
  out.signed_distance_m = (r - out.foot).dot(e1.cross(e2).normalized());
  return out;
}

SurfacePoint map_to_surface(const PatchView& v, Space space, const Vec2& p, TriangleIndex hint) {
  SurfacePoint out;
  out.location = locate(v.canonical(space), p, hint);
  if (out.location.triangle == kNoTriangle) return out;
  out.position = surface_position(v, out.location.triangle, out.location.bary);
  out.normal = shaded_normal(v, out.location.triangle, out.location.bary);
  return out;
}

Vec2 map_between(const PatchView& v, Space from, const Vec2& p, TriangleIndex hint,
                 Location* location) {
  const Location loc = locate(v.canonical(from), p, hint);
  if (location) *location = loc;
  if (loc.triangle == kNoTriangle) return p;
  const Space to = from == Space::kScs ? Space::kDcs : Space::kScs;
  return canonical_point(v, to, loc.triangle, loc.bary);
}

Vec2 map_to_canonical(const PatchView& v, Space to, TriangleIndex k, const Vec3& r,
                      double* signed_distance_m) {
  const PlaneProjection proj = project_onto_triangle(v, k, r);
  if (signed_distance_m) *signed_distance_m = proj.signed_distance_m;
  return canonical_point(v, to, k, proj.bary);
}

Vec3 physical_tangent(const PatchView& v, Space space, TriangleIndex k, TangentGroup group) {
  Space via = space;
  Vec2 tangent = Vec2::UnitX();
  if (group == TangentGroup::kPrincipal) {
    via = Space::kScs;
    tangent = v.topology->principal_tangent_scs[static_cast<std::size_t>(k)];
  }
  // T_p · T_c⁻¹ · tangent.
  return surface_vector(v, k, barycentric_rate(v, via, k, tangent));
}

Mat3 tool_rotation(const Vec3& n, const Vec3& tangent, double spin_rad) {
  const Vec3 z = -n;
  Vec3 x = tangent - tangent.dot(n) * n;
  double len = x.norm();
  if (!(len > 1e-9 * std::max(1.0, tangent.norm()))) {
    // Deterministic perpendicular: the base axis least aligned with n (first on ties).
    Eigen::Index i = 0;
    if (std::abs(n.y()) < std::abs(n[i])) i = 1;
    if (std::abs(n.z()) < std::abs(n[i])) i = 2;
    const Vec3 axis = Vec3::Unit(i);
    x = axis - axis.dot(n) * n;
    len = x.norm();
  }
  x /= len;
  const Vec3 y = z.cross(x);
  Mat3 r;
  if (spin_rad != 0.0) {
    const double c = std::cos(spin_rad), s = std::sin(spin_rad);
    r.col(0) = c * x + s * y;
    r.col(1) = -s * x + c * y;
  } else {
    r.col(0) = x;
    r.col(1) = y;
  }
  r.col(2) = z;
  return r;
}

Pose surface_pose(const PatchView& v, Space space, const Location& loc, double offset_m,
                  TangentGroup group, double spin_rad) {
  Pose pose;
  const Vec3 n = shaded_normal(v, loc.triangle, loc.bary);
  pose.position = surface_position(v, loc.triangle, loc.bary) + offset_m * n;
  pose.rotation = tool_rotation(n, physical_tangent(v, space, loc.triangle, group), spin_rad);
  return pose;
}

}  // namespace imp::geo
