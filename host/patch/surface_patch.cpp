#include "host/patch/surface_patch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "host/surface/mesh_check.hpp"

namespace imp::host {

std::string_view to_string(PatchStatus status) {
  switch (status) {
    case PatchStatus::kOk:
      return "ok";
    case PatchStatus::kSizeMismatch:
      return "surface arrays do not have the selection-time vertex count";
    case PatchStatus::kBadNormal:
      return "patch vertex normal is not finite or not unit";
    case PatchStatus::kSeedAxisFailed:
      return "carried seed axis is (nearly) parallel to the seed normal";
    case PatchStatus::kDemFailed:
      return "DEM failed";
    case PatchStatus::kIncomplete:
      return "DEM did not reach every patch vertex";
    case PatchStatus::kInvalidState:
      return "patch state fails validation";
  }
  return "unknown patch status";
}

namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Tri = std::array<int, 3>;

constexpr double kNormalTolerance = 1e-3;

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("patch selection: " + what);
}

Vec3 to_vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

/// For each pair of selected triangles sharing an edge: the two triangle indices (positions in
/// `tris`) and the edge's vertices.
struct SharedEdge {
  int a = 0;
  int b = 0;
  int v0 = 0;
  int v1 = 0;
};

std::vector<SharedEdge> shared_edges(const std::vector<Tri>& tris) {
  struct Half {
    int lo, hi, t;
  };
  std::vector<Half> halves;
  halves.reserve(3 * tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      const int x = tris[t][k];
      const int y = tris[t][(k + 1) % 3];
      halves.push_back({std::min(x, y), std::max(x, y), static_cast<int>(t)});
    }
  }
  std::sort(halves.begin(), halves.end(), [](const Half& p, const Half& q) {
    return p.lo != q.lo ? p.lo < q.lo : (p.hi != q.hi ? p.hi < q.hi : p.t < q.t);
  });
  std::vector<SharedEdge> out;
  for (std::size_t i = 0; i + 1 < halves.size(); ++i) {
    if (halves[i].lo == halves[i + 1].lo && halves[i].hi == halves[i + 1].hi) {
      out.push_back({halves[i].t, halves[i + 1].t, halves[i].lo, halves[i].hi});
    }
  }
  return out;
}

/// Keeps the triangles of `selected` (surface triangle indices) that form the edge-connected
/// piece around `seed` with every vertex a single fan; returns the kept ones in ascending order.
std::vector<int> clean_selection(const TriangleMesh& surface, std::vector<int> selected,
                                 int seed) {
  for (int iteration = 0; iteration < 64; ++iteration) {
    std::vector<Tri> tris;
    tris.reserve(selected.size());
    for (const int t : selected) tris.push_back(surface.triangles[static_cast<std::size_t>(t)]);
    const auto edges = shared_edges(tris);
    // Edge-connected component of the triangles around the seed.
    UnionFind pieces(tris.size());
    for (const auto& e : edges) pieces.unite(static_cast<std::size_t>(e.a), static_cast<std::size_t>(e.b));
    std::size_t seed_piece = std::numeric_limits<std::size_t>::max();
    for (std::size_t t = 0; t < tris.size() && seed_piece == std::numeric_limits<std::size_t>::max(); ++t) {
      for (const int v : tris[t]) {
        if (v == seed) {
          seed_piece = pieces.find(t);
          break;
        }
      }
    }
    if (seed_piece == std::numeric_limits<std::size_t>::max()) return {};
    // Fans: corners (3t + k) around a vertex joined across shared edges.
    UnionFind fans(3 * tris.size());
    auto corner = [&](int t, int v) {
      const auto& f = tris[static_cast<std::size_t>(t)];
      return static_cast<std::size_t>(3 * t + (f[0] == v ? 0 : (f[1] == v ? 1 : 2)));
    };
    for (const auto& e : edges) {
      fans.unite(corner(e.a, e.v0), corner(e.b, e.v0));
      fans.unite(corner(e.a, e.v1), corner(e.b, e.v1));
    }
    // Per vertex: the size of each fan; keep only the largest fan (or the seed's piece fan).
    std::vector<int> fan_size(3 * tris.size(), 0);
    for (std::size_t c = 0; c < 3 * tris.size(); ++c) {
      if (pieces.find(c / 3) == seed_piece) ++fan_size[fans.find(c)];
    }
    std::vector<std::size_t> best_fan(surface.vertices.size(), std::numeric_limits<std::size_t>::max());
    for (std::size_t c = 0; c < 3 * tris.size(); ++c) {
      if (pieces.find(c / 3) != seed_piece) continue;
      const auto v = static_cast<std::size_t>(tris[c / 3][c % 3]);
      const std::size_t root = fans.find(c);
      auto& best = best_fan[v];
      if (best == std::numeric_limits<std::size_t>::max() || fan_size[root] > fan_size[best] ||
          (fan_size[root] == fan_size[best] && root < best)) {
        best = root;
      }
    }
    std::vector<int> kept;
    bool removed = false;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (pieces.find(t) != seed_piece) {
        removed = true;
        continue;
      }
      bool keep = true;
      for (std::size_t k = 0; k < 3; ++k) {
        if (fans.find(3 * t + k) != best_fan[static_cast<std::size_t>(tris[t][k])]) keep = false;
      }
      if (keep) {
        kept.push_back(selected[t]);
      } else {
        removed = true;
      }
    }
    if (!removed) return kept;
    selected = std::move(kept);
  }
  fail("could not clean the selection into a manifold piece around the seed");
}

}  // namespace

SurfacePatch::SurfacePatch(const TriangleMesh& surface, std::span<const Vec3> normals,
                           const PatchConfig& config, std::uint64_t session_id)
    : surface_vertex_count_(surface.vertices.size()),
      carrier_(to_vec(config.reference_direction)) {
  const std::size_t nv = surface.vertices.size();
  if (normals.size() != nv) {
    fail("the surface has " + std::to_string(nv) + " vertices but " +
         std::to_string(normals.size()) + " normals");
  }
  try {
    SurfaceCheckOptions options;
    options.require_connected = false;  // only the piece around the seed matters
    check_surface_mesh(surface, MeshSource{}, options);
  } catch (const SurfaceMeshError& e) {
    fail(std::string("the tracked surface is unusable: ") + e.what());
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (!surface.vertices[v].allFinite()) fail("surface vertex " + std::to_string(v) + " is not finite");
    if (!normals[v].allFinite() || std::abs(normals[v].norm() - 1.0) > kNormalTolerance) {
      fail("the normal of surface vertex " + std::to_string(v) + " is not a unit vector");
    }
  }
  if (!(config.radius_m > 0.0) || !std::isfinite(config.radius_m)) {
    fail("radius " + std::to_string(config.radius_m) + " m must be positive and finite");
  }

  // Seed: configured index, or the used vertex nearest to the configured point.
  std::vector<std::uint8_t> used(nv, 0);
  for (const auto& t : surface.triangles) {
    for (const int v : t) used[static_cast<std::size_t>(v)] = 1;
  }
  int seed = -1;
  if (config.seed_vertex >= 0) {
    if (config.seed_vertex >= static_cast<std::int64_t>(nv) ||
        !used[static_cast<std::size_t>(config.seed_vertex)]) {
      fail("seed_vertex " + std::to_string(config.seed_vertex) +
           " is not a vertex of the surface's triangles (" + std::to_string(nv) + " vertices)");
    }
    seed = static_cast<int>(config.seed_vertex);
  } else {
    const Vec3 target = to_vec(config.seed_point_m);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t v = 0; v < nv; ++v) {
      const double d = (surface.vertices[v] - target).squaredNorm();
      if (used[v] && d < best) {
        best = d;
        seed = static_cast<int>(v);
      }
    }
  }
  const auto seed_index = static_cast<std::size_t>(seed);

  // The SCS seed axis, and the DEM on the whole surface to find the patch.
  Vec3 axis;
  if (carrier_.advance(normals[seed_index], axis) != dem::DemStatus::kOk) {
    fail("reference_direction is (nearly) parallel to the surface normal at the seed vertex " +
         std::to_string(seed));
  }
  scs_seed_axis_ = axis;
  seed_axis_ = axis;
  {
    // The patch covers the geodesic disc of the radius: it takes every triangle that has a
    // vertex inside the disc, so that a path planned anywhere within the radius lies on the
    // patch (triangles wholly inside would leave the disc's rim uncovered by up to an edge,
    // where the target clamps the path onto the patch's border). Their outer vertices are at
    // most an edge beyond the radius, so the DEM runs that far (and half an edge more, for the
    // DEM's own error).
    double longest_edge = 0.0;
    for (const auto& tri : surface.triangles) {
      for (std::size_t k = 0; k < 3; ++k) {
        const Eigen::Vector3d edge = surface.vertices[static_cast<std::size_t>(tri[k])] -
                                     surface.vertices[static_cast<std::size_t>(tri[(k + 1) % 3])];
        longest_edge = std::max(longest_edge, edge.norm());
      }
    }
    const dem::MeshAdjacency full(nv, surface.triangles);
    dem::DemWorkspace ws(nv);
    const auto status =
        dem::compute_dem(full, surface.vertices, normals, {static_cast<std::uint32_t>(seed), axis},
                         config.radius_m + 1.5 * longest_edge, ws);
    if (status != dem::DemStatus::kOk) {
      fail("the DEM on the surface failed: " + std::string(dem::to_string(status)) + " (vertex " +
           std::to_string(ws.failed_vertex()) + ")");
    }
    std::vector<int> selected;
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      const auto& tri = surface.triangles[t];
      const auto a = static_cast<std::size_t>(tri[0]), b = static_cast<std::size_t>(tri[1]),
                 c = static_cast<std::size_t>(tri[2]);
      const double nearest = std::min({ws.distance(a), ws.distance(b), ws.distance(c)});
      if (ws.reached(a) && ws.reached(b) && ws.reached(c) && nearest <= config.radius_m) {
        selected.push_back(static_cast<int>(t));
      }
    }
    selected = clean_selection(surface, std::move(selected), seed);
    if (selected.empty()) {
      fail("no surface triangle reaches within radius " + std::to_string(config.radius_m) +
           " m of seed vertex " + std::to_string(seed));
    }
    // Patch vertices in the DEM's freeze order (the seed first).
    std::vector<std::int32_t> patch_of(nv, -1);
    std::vector<std::uint8_t> in_patch(nv, 0);
    for (const int t : selected) {
      for (const int v : surface.triangles[static_cast<std::size_t>(t)]) in_patch[static_cast<std::size_t>(v)] = 1;
    }
    for (const std::int32_t v : ws.order()) {
      if (in_patch[static_cast<std::size_t>(v)]) {
        patch_of[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(surface_vertex_.size());
        surface_vertex_.push_back(v);
      }
    }
    if (surface_vertex_.empty() || surface_vertex_[0] != seed) fail("internal: the seed is not in its patch");
    if (surface_vertex_.size() > geo::kMaxVertices || selected.size() > geo::kMaxTriangles) {
      fail("the patch of radius " + std::to_string(config.radius_m) + " m has " +
           std::to_string(surface_vertex_.size()) + " vertices and " +
           std::to_string(selected.size()) + " triangles, over the capacity of " +
           std::to_string(geo::kMaxVertices) + " / " + std::to_string(geo::kMaxTriangles) +
           " (protocol/capacities.hpp): reduce the radius or coarsen the mesh");
    }
    surface_triangle_.assign(selected.begin(), selected.end());
    topology_ = std::make_unique<geo::PatchTopology>();
    auto& topo = *topology_;
    topo.session_id = session_id;
    topo.vertex_count = static_cast<std::uint32_t>(surface_vertex_.size());
    topo.triangle_count = static_cast<std::uint32_t>(surface_triangle_.size());
    topo.seed_vertex = 0;
    for (std::size_t k = 0; k < surface_triangle_.size(); ++k) {
      const auto& tri = surface.triangles[static_cast<std::size_t>(surface_triangle_[k])];
      for (std::size_t c = 0; c < 3; ++c) {
        topo.triangles[k][c] = static_cast<geo::VertexIndex>(patch_of[static_cast<std::size_t>(tri[c])]);
      }
    }
  }
  auto& topo = *topology_;
  const std::size_t n = surface_vertex_.size();

  // SCS: the DEM on the patch itself, as every later frame computes the DCS.
  std::vector<std::array<int, 3>> patch_tris(surface_triangle_.size());
  for (std::size_t k = 0; k < patch_tris.size(); ++k) {
    for (std::size_t c = 0; c < 3; ++c) patch_tris[k][c] = topo.triangles[k][c];
  }
  adjacency_ = dem::MeshAdjacency(n, patch_tris);
  workspace_ = dem::DemWorkspace(n);
  std::vector<Vec3> p(n);
  std::vector<Vec3> nn(n);
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = surface.vertices[static_cast<std::size_t>(surface_vertex_[i])];
    nn[i] = normals[static_cast<std::size_t>(surface_vertex_[i])].normalized();
  }
  const auto status = dem::compute_dem(adjacency_, p, nn, {0, scs_seed_axis_},
                                       std::numeric_limits<double>::infinity(), workspace_);
  if (status != dem::DemStatus::kOk || workspace_.reached_count() != n) {
    fail("the DEM on the patch failed: " + std::string(dem::to_string(status)));
  }
  for (std::size_t i = 0; i < n; ++i) topo.uv_scs[i] = workspace_.uv()[i];
  {
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& x : p) centroid += x;
    centroid /= static_cast<double>(n);
    scs_offset_.resize(n);
    for (std::size_t i = 0; i < n; ++i) scs_offset_[i] = p[i] - centroid;
  }
  for (std::size_t k = 0; k < patch_tris.size(); ++k) {
    const auto& t = topo.triangles[k];
    const Vec2 a = topo.uv_scs[t[1]] - topo.uv_scs[t[0]];
    const Vec2 b = topo.uv_scs[t[2]] - topo.uv_scs[t[0]];
    if (a.x() * b.y() - a.y() * b.x() <= 0.0) {
      fail("patch triangle " + std::to_string(k) + " (surface triangle " +
           std::to_string(surface_triangle_[k]) +
           ") is clockwise in SCS: the map folds there (reduce the radius) or the surface "
           "normals point inwards");
    }
  }

  // Group B: principal directions at selection time, on the whole surface (so that boundary
  // triangles of the patch see their full neighbourhood), mapped into SCS.
  const auto all_curvature = estimate_face_curvatures(surface.vertices, surface.triangles, normals);
  curvature_.resize(surface_triangle_.size());
  umbilic_.assign(surface_triangle_.size(), 0);
  std::vector<Vec2> direction(surface_triangle_.size(), Vec2::UnitX());
  for (std::size_t k = 0; k < surface_triangle_.size(); ++k) {
    const FaceCurvature& c = all_curvature[static_cast<std::size_t>(surface_triangle_[k])];
    curvature_[k] = c;
    const double spread = c.k_max - c.k_min;
    const double scale = std::max(std::abs(c.k_max), std::abs(c.k_min));
    if (!(spread >= config.umbilic_relative * scale + config.umbilic_absolute_1pm)) {
      umbilic_[k] = 1;
      continue;
    }
    const auto& t = topo.triangles[k];
    Eigen::Matrix<double, 3, 2> tp;
    tp << p[t[1]] - p[t[0]], p[t[2]] - p[t[0]];
    Eigen::Matrix2d ts;
    ts << topo.uv_scs[t[1]] - topo.uv_scs[t[0]], topo.uv_scs[t[2]] - topo.uv_scs[t[0]];
    // Physical → SCS affine map of the triangle, applied to the in-plane direction:
    // d_scs = T_sc (T_pᵀ T_p)⁻¹ T_pᵀ d (cf. eq. 7 read backwards).
    const Vec2 local = (tp.transpose() * tp).inverse() * (tp.transpose() * c.direction_max);
    const Vec2 d = ts * local;
    if (!(d.norm() > 0.0) || !d.allFinite()) {
      umbilic_[k] = 1;
      continue;
    }
    direction[k] = d.normalized();
  }
  // Principal directions are defined up to sign: walk the triangles breadth-first from the
  // seed and flip each to agree with the neighbour it was reached from.
  {
    const auto edges = shared_edges(patch_tris);
    std::vector<std::vector<int>> neighbours(patch_tris.size());
    for (const auto& e : edges) {
      neighbours[static_cast<std::size_t>(e.a)].push_back(e.b);
      neighbours[static_cast<std::size_t>(e.b)].push_back(e.a);
    }
    std::vector<std::uint8_t> done(patch_tris.size(), 0);
    std::vector<int> queue;
    for (std::size_t k = 0; k < patch_tris.size(); ++k) {
      const auto& t = patch_tris[k];
      if (t[0] == 0 || t[1] == 0 || t[2] == 0) {
        if (direction[k].x() < 0.0) direction[k] = -direction[k];
        done[k] = 1;
        queue.push_back(static_cast<int>(k));
        break;
      }
    }
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const auto from = static_cast<std::size_t>(queue[head]);
      for (const int to : neighbours[from]) {
        const auto k = static_cast<std::size_t>(to);
        if (done[k]) continue;
        if (!umbilic_[k] && direction[k].dot(direction[from]) < 0.0) direction[k] = -direction[k];
        done[k] = 1;
        queue.push_back(to);
      }
    }
  }
  for (std::size_t k = 0; k < surface_triangle_.size(); ++k) topo.principal_tangent_scs[k] = direction[k];

  const geo::Validation v = geo::validate_topology(topo);
  if (!v.ok()) {
    fail("the patch topology is invalid: " + std::string(geo::to_string(v.error)) + " (element " +
         std::to_string(v.element) + ")");
  }
}

std::size_t SurfacePatch::umbilic_count() const {
  return static_cast<std::size_t>(std::count(umbilic_.begin(), umbilic_.end(), std::uint8_t{1}));
}

PatchUpdate SurfacePatch::update(std::span<const Vec3> positions, std::span<const Vec3> normals,
                                 geo::PatchState& state) {
  PatchUpdate out;
  if (positions.size() != surface_vertex_count_ || normals.size() != surface_vertex_count_) {
    out.status = PatchStatus::kSizeMismatch;
    return out;
  }
  const std::size_t n = surface_vertex_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(surface_vertex_[i]);
    const Vec3& normal = normals[s];
    const double len = normal.norm();
    if (!std::isfinite(len) || std::abs(len - 1.0) > kNormalTolerance) {
      out.status = PatchStatus::kBadNormal;
      out.element = static_cast<std::uint32_t>(i);
      return out;
    }
    state.position[i] = positions[s];
    state.normal[i] = normal / len;
  }
  state.vertex_count = static_cast<std::uint32_t>(n);
  // The seed axis carried with the material: the best-fit rotation R of the patch since
  // selection (Kabsch: H = Σ q₀ᵢ (qᵢ − q̄)ᵀ = U S Vᵀ, R = V diag(1, 1, det(V Uᵀ)) Uᵀ), applied to
  // the SCS axis and projected onto the seed's tangent plane. Fixed-size Eigen: no allocation.
  Vec3 centroid = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) centroid += state.position[i];
  centroid /= static_cast<double>(n);
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) h += scs_offset_[i] * (state.position[i] - centroid).transpose();
  Vec3 axis = Vec3::Zero();
  bool fitted = false;
  if (h.allFinite()) {
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d sv = svd.singularValues();
    // The rotation about the normal needs two well-determined directions (a planar patch is fine).
    if (sv[1] > 1e-9 * std::max(sv[0], 1e-300)) {
      Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
      d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
      const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
      const Vec3& n0 = state.normal[0];
      const Vec3 turned = r * scs_seed_axis_;
      const Vec3 projected = turned - n0 * n0.dot(turned);
      if (projected.norm() >= 0.1) {
        axis = projected.normalized();
        fitted = true;
      }
    }
  }
  if (!fitted && carrier_.advance(state.normal[0], axis) != dem::DemStatus::kOk) {
    out.status = PatchStatus::kSeedAxisFailed;
    return out;
  }
  seed_axis_ = axis;
  const std::span<const Vec3> p(state.position.data(), n);
  const std::span<const Vec3> nn(state.normal.data(), n);
  out.dem = dem::compute_dem(adjacency_, p, nn, {0, axis},
                             std::numeric_limits<double>::infinity(), workspace_);
  if (out.dem != dem::DemStatus::kOk) {
    out.status = PatchStatus::kDemFailed;
    out.element = workspace_.failed_vertex();
    return out;
  }
  if (workspace_.reached_count() != n) {
    out.status = PatchStatus::kIncomplete;
    return out;
  }
  const auto uv = workspace_.uv();
  for (std::size_t i = 0; i < n; ++i) state.uv_dcs[i] = uv[i];
  out.validation = geo::validate_state(*topology_, state);
  if (!out.validation.ok()) {
    out.status = PatchStatus::kInvalidState;
    out.element = out.validation.element;
  }
  return out;
}

double SurfacePatch::visible_fraction(std::span<const std::uint8_t> surface_visible) const {
  if (surface_visible.size() != surface_vertex_count_ || surface_vertex_.empty()) return 0.0;
  std::size_t visible = 0;
  for (const std::int32_t s : surface_vertex_) {
    if (surface_visible[static_cast<std::size_t>(s)] != 0) ++visible;
  }
  return static_cast<double>(visible) / static_cast<double>(surface_vertex_.size());
}

double dcs_rotation_rad(const geo::PatchTopology& topology, const geo::PatchState& state) {
  if (topology.vertex_count != state.vertex_count) return 0.0;
  double sin_sum = 0.0;
  double cos_sum = 0.0;
  for (std::uint32_t v = 0; v < topology.vertex_count; ++v) {
    const geo::Vec2& a = topology.uv_scs[v];
    const geo::Vec2& b = state.uv_dcs[v];
    cos_sum += a.dot(b);
    sin_sum += a.x() * b.y() - a.y() * b.x();
  }
  return std::atan2(sin_sum, cos_sum);
}

}  // namespace imp::host
