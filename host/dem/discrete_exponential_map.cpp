#include "host/dem/discrete_exponential_map.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Geometry>

namespace imp::dem {

std::string_view to_string(DemStatus status) {
  switch (status) {
    case DemStatus::kOk:
      return "ok";
    case DemStatus::kSizeMismatch:
      return "positions, normals and workspace do not match the adjacency's vertex count";
    case DemStatus::kSeedOutOfRange:
      return "seed vertex out of range";
    case DemStatus::kNonFiniteInput:
      return "non-finite position or normal";
    case DemStatus::kBadNormal:
      return "vertex normal is not a unit vector";
    case DemStatus::kBadSeedAxis:
      return "seed axis is not finite or (nearly) parallel to the seed normal";
    case DemStatus::kBadRadius:
      return "radius is not positive";
    case DemStatus::kOppositeNormals:
      return "a vertex normal is (nearly) opposite to the seed normal";
  }
  return "unknown DEM status";
}

Vec3 rotate_between(const Vec3& from, const Vec3& to, const Vec3& v) {
  // Rodrigues' formula with k = from × to (|k| = sin θ) and c = cos θ:
  //   R v = c v + k × v + k (k·v) / (1 + c).
  const Vec3 k = from.cross(to);
  const double c = from.dot(to);
  return c * v + k.cross(v) + k * (k.dot(v) / (1.0 + c));
}

DemWorkspace::DemWorkspace(std::size_t vertex_count)
    : stamp_(vertex_count, 0),
      state_(vertex_count, kOpen),
      uv_(vertex_count, Vec2::Constant(std::numeric_limits<double>::quiet_NaN())),
      sum_wu_(vertex_count, Vec2::Zero()),
      sum_w_(vertex_count, 0.0),
      key_(vertex_count, 0.0),
      e1_(vertex_count, Vec3::Zero()),
      e2_(vertex_count, Vec3::Zero()),
      heap_pos_(vertex_count, -1),
      heap_(vertex_count, 0),
      order_(vertex_count, 0) {}

void DemWorkspace::begin_call() {
  // Every uv_ entry is NaN except those the previous call froze: clear them.
  for (std::size_t i = 0; i < reached_count_; ++i) {
    uv_[static_cast<std::size_t>(order_[i])] =
        Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  ++generation_;
  if (generation_ == 0) {  // wrapped after 2^32 calls: clear the stamps once
    for (auto& s : stamp_)
      s = 0;
    generation_ = 1;
  }
  heap_size_ = 0;
  reached_count_ = 0;
}

void DemWorkspace::sift_up(std::size_t i) {
  const std::int32_t v = heap_[i];
  const double k = key_[static_cast<std::size_t>(v)];
  while (i > 0) {
    const std::size_t parent = (i - 1) / 2;
    const std::int32_t p = heap_[parent];
    if (!(k < key_[static_cast<std::size_t>(p)])) break;
    heap_[i] = p;
    heap_pos_[static_cast<std::size_t>(p)] = static_cast<std::int32_t>(i);
    i = parent;
  }
  heap_[i] = v;
  heap_pos_[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(i);
}

void DemWorkspace::sift_down(std::size_t i) {
  const std::int32_t v = heap_[i];
  const double k = key_[static_cast<std::size_t>(v)];
  while (true) {
    std::size_t child = 2 * i + 1;
    if (child >= heap_size_) break;
    if (child + 1 < heap_size_ && key_[static_cast<std::size_t>(heap_[child + 1])] <
                                      key_[static_cast<std::size_t>(heap_[child])]) {
      ++child;
    }
    const std::int32_t c = heap_[child];
    if (!(key_[static_cast<std::size_t>(c)] < k)) break;
    heap_[i] = c;
    heap_pos_[static_cast<std::size_t>(c)] = static_cast<std::int32_t>(i);
    i = child;
  }
  heap_[i] = v;
  heap_pos_[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(i);
}

void DemWorkspace::heap_push(std::int32_t v) {
  heap_[heap_size_] = v;
  ++heap_size_;
  sift_up(heap_size_ - 1);
}

void DemWorkspace::heap_update(std::int32_t v) {
  const auto i = static_cast<std::size_t>(heap_pos_[static_cast<std::size_t>(v)]);
  sift_up(i);
  sift_down(static_cast<std::size_t>(heap_pos_[static_cast<std::size_t>(v)]));
}

std::int32_t DemWorkspace::heap_pop() {
  const std::int32_t top = heap_[0];
  heap_pos_[static_cast<std::size_t>(top)] = -1;
  --heap_size_;
  if (heap_size_ > 0) {
    heap_[0] = heap_[heap_size_];
    sift_down(0);
  }
  return top;
}

namespace {

constexpr double kUnitTolerance = 1e-3;     ///< accepted | |n| − 1 |
constexpr double kMinAxisProjection = 0.1;  ///< |P_n x| below this: axis too close to n
constexpr double kMinOneplusCos = 1e-6;     ///< 1 + n_s·n_r below this: opposite normals

bool finite(const Vec3& v) {
  return v.allFinite();
}

}  // namespace

DemStatus compute_dem(const MeshAdjacency& adjacency, std::span<const Vec3> positions,
                      std::span<const Vec3> normals, const DemSeed& seed, double radius_m,
                      DemWorkspace& ws) {
  const std::size_t n = adjacency.vertex_count();
  if (positions.size() != n || normals.size() != n || ws.vertex_count() != n) {
    return DemStatus::kSizeMismatch;
  }
  if (seed.vertex >= n) return DemStatus::kSeedOutOfRange;
  if (!(radius_m > 0.0)) return DemStatus::kBadRadius;

  const std::size_t s = seed.vertex;
  const Vec3& n_s = normals[s];
  if (!finite(positions[s]) || !finite(n_s)) {
    ws.failed_vertex_ = seed.vertex;
    return DemStatus::kNonFiniteInput;
  }
  if (std::abs(n_s.norm() - 1.0) > kUnitTolerance) {
    ws.failed_vertex_ = seed.vertex;
    return DemStatus::kBadNormal;
  }
  if (!finite(seed.x_axis)) return DemStatus::kBadSeedAxis;
  const Vec3 x_proj = seed.x_axis - n_s * n_s.dot(seed.x_axis);
  const double x_norm = x_proj.norm();
  if (!(x_norm >= kMinAxisProjection * seed.x_axis.norm()) || !(x_norm > 0.0)) {
    return DemStatus::kBadSeedAxis;
  }
  const Vec3 e1_s = x_proj / x_norm;
  const Vec3 e2_s = n_s.cross(e1_s);

  ws.begin_call();
  const std::uint32_t gen = ws.generation_;
  auto touch = [&](std::size_t v) {
    ws.stamp_[v] = gen;
    ws.state_[v] = DemWorkspace::kOpen;
    ws.sum_wu_[v].setZero();
    ws.sum_w_[v] = 0.0;
    ws.heap_pos_[v] = -1;
  };
  auto freeze = [&](std::size_t v, const Vec2& uv) {
    ws.state_[v] = DemWorkspace::kFrozen;
    ws.uv_[v] = uv;
    ws.order_[ws.reached_count_++] = static_cast<std::int32_t>(v);
  };

  touch(s);
  freeze(s, Vec2::Zero());
  ws.e1_[s] = e1_s;
  ws.e2_[s] = e2_s;

  std::size_t r = s;
  while (true) {
    // Relax the unfrozen neighbours of the newly frozen vertex r.
    const Vec3& p_r = positions[r];
    const Vec3& e1 = ws.e1_[r];
    const Vec3& e2 = ws.e2_[r];
    const Vec3& n_r = normals[r];
    const Vec2 u_r = ws.uv_[r];
    for (const std::int32_t qi : adjacency.neighbours(r)) {
      const auto q = static_cast<std::size_t>(qi);
      if (ws.stamp_[q] != gen) {
        if (!finite(positions[q]) || !finite(normals[q])) {
          ws.failed_vertex_ = static_cast<std::uint32_t>(q);
          return DemStatus::kNonFiniteInput;
        }
        if (std::abs(normals[q].squaredNorm() - 1.0) > 2.0 * kUnitTolerance) {
          ws.failed_vertex_ = static_cast<std::uint32_t>(q);
          return DemStatus::kBadNormal;
        }
        touch(q);
      } else if (ws.state_[q] == DemWorkspace::kFrozen) {
        continue;
      }
      const Vec3 d = positions[q] - p_r;
      const double len2 = d.squaredNorm();
      if (!(len2 > 0.0)) continue;  // coincident vertices carry no direction
      const double len = std::sqrt(len2);
      // The edge in r's tangent plane, in r's transported frame, rescaled to the edge length
      // (the projection alone would shorten every step by cos of the edge's slope).
      Vec2 step(d.dot(e1), d.dot(e2));
      const double d_normal = d.dot(n_r);
      const double in_plane = std::sqrt(std::max(len2 - d_normal * d_normal, 0.0));
      if (in_plane > 0.0) step *= len / in_plane;
      const double w = 1.0 / len;
      ws.sum_wu_[q] += w * (u_r + step);
      ws.sum_w_[q] += w;
      ws.key_[q] = (ws.sum_wu_[q] / ws.sum_w_[q]).norm();
      if (ws.state_[q] == DemWorkspace::kOpen) {
        ws.state_[q] = DemWorkspace::kQueued;
        ws.heap_push(qi);
      } else {
        ws.heap_update(qi);
      }
    }
    // Freeze the closest queued vertex, if it is within the radius.
    if (ws.heap_size_ == 0) break;
    const auto next = static_cast<std::size_t>(ws.heap_[0]);
    if (ws.key_[next] > radius_m) break;
    (void)ws.heap_pop();
    const Vec3& n_q = normals[next];
    const double one_plus_cos = 1.0 + n_s.dot(n_q);
    if (one_plus_cos < kMinOneplusCos) {
      ws.failed_vertex_ = static_cast<std::uint32_t>(next);
      return DemStatus::kOppositeNormals;
    }
    freeze(next, ws.sum_wu_[next] / ws.sum_w_[next]);
    ws.e1_[next] = rotate_between(n_s, n_q, e1_s);
    ws.e2_[next] = rotate_between(n_s, n_q, e2_s);
    r = next;
  }
  return DemStatus::kOk;
}

}  // namespace imp::dem
