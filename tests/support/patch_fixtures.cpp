#include "tests/support/patch_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace imp::test {

using geo::Vec2;
using geo::Vec3;

void PatchFixture::finalize() {
  const geo::Validation vt = geo::validate_topology(topology);
  ASSERT_TRUE(vt.ok()) << geo::to_string(vt.error) << " at " << vt.element;
  ASSERT_EQ(geo::build_patch_index(topology, index), geo::IndexError::kOk);
  ASSERT_EQ(geo::build_triangle_grid(topology, state.uv_dcs.data(), dcs_grid),
            geo::IndexError::kOk);
  const geo::Validation vs = geo::validate_state(topology, state);
  ASSERT_TRUE(vs.ok()) << geo::to_string(vs.error) << " at " << vs.element;
}

namespace {

// Height field and its gradient: gentle bumps, curvature radius well above the patch size.
double height(const Vec2& p) {
  return 0.02 * std::sin(9.0 * p.x() + 0.3) * std::cos(7.0 * p.y() - 0.2) + 0.8 * p.squaredNorm();
}
Vec2 height_gradient(const Vec2& p) {
  const double gx = 0.02 * 9.0 * std::cos(9.0 * p.x() + 0.3) * std::cos(7.0 * p.y() - 0.2) +
                    1.6 * p.x();
  const double gy = -0.02 * 7.0 * std::sin(9.0 * p.x() + 0.3) * std::sin(7.0 * p.y() - 0.2) +
                    1.6 * p.y();
  return {gx, gy};
}

// A smooth distortion close to the identity (Jacobian stays positive definite).
Vec2 breathe(const Vec2& p) {
  return {p.x() * 1.08 + 0.004 * std::sin(30.0 * p.y()), p.y() * 0.95 + 0.003 * std::cos(25.0 * p.x())};
}

}  // namespace

std::unique_ptr<PatchFixture> make_grid_patch(int nx, int ny, double size, double jitter,
                                              std::uint32_t seed) {
  auto f = std::make_unique<PatchFixture>();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::bernoulli_distribution coin(0.5);
  const double hx = size / nx, hy = size / ny;
  auto& t = f->topology;
  t.session_id = seed;
  t.vertex_count = static_cast<std::uint32_t>((nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const auto v = static_cast<std::size_t>(j * (nx + 1) + i);
      Vec2 p(i * hx - 0.5 * size, j * hy - 0.5 * size);
      if (i > 0 && i < nx && j > 0 && j < ny) p += jitter * Vec2(uni(rng) * hx, uni(rng) * hy);
      t.uv_scs[v] = p;
      f->state.uv_dcs[v] = breathe(p);
      f->state.position[v] = Vec3(p.x(), p.y(), height(p)) + Vec3(0.26, 0.025, 0.18);
      const Vec2 g = height_gradient(p);
      f->state.normal[v] = Vec3(-g.x(), -g.y(), 1.0).normalized();
    }
  }
  std::uint32_t k = 0;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const auto a = static_cast<geo::VertexIndex>(j * (nx + 1) + i);
      const auto b = static_cast<geo::VertexIndex>(a + 1);
      const auto c = static_cast<geo::VertexIndex>(a + nx + 1);
      const auto d = static_cast<geo::VertexIndex>(c + 1);
      if (coin(rng)) {
        t.triangles[k++] = {a, b, d};
        t.triangles[k++] = {a, d, c};
      } else {
        t.triangles[k++] = {a, b, c};
        t.triangles[k++] = {b, d, c};
      }
    }
  }
  t.triangle_count = k;
  for (std::uint32_t q = 0; q < k; ++q) {
    const double ang = 0.3 * uni(rng);
    t.principal_tangent_scs[q] = Vec2(std::cos(ang), std::sin(ang));
  }
  t.seed_vertex = static_cast<std::uint32_t>((ny / 2) * (nx + 1) + nx / 2);
  f->state.vertex_count = t.vertex_count;
  f->finalize();
  return f;
}

std::unique_ptr<PatchFixture> make_sphere_cap_patch(double R, double cap, double edge,
                                                    const Vec3& center, double* max_edge) {
  auto f = std::make_unique<PatchFixture>();
  auto& t = f->topology;
  const double pi = std::numbers::pi;
  const int rings = std::max(1, static_cast<int>(std::round(cap / edge)));
  std::vector<int> ring_start{0}, ring_size{1};
  std::vector<Vec2> uv{Vec2::Zero()};
  for (int r = 1; r <= rings; ++r) {
    const double rho = cap * r / rings;
    const int n = std::max(6, static_cast<int>(std::round(2 * pi * rho / edge)));
    ring_start.push_back(static_cast<int>(uv.size()));
    ring_size.push_back(n);
    const double phase = (r % 2) * pi / n;
    for (int i = 0; i < n; ++i) {
      const double phi = 2 * pi * i / n + phase;
      uv.emplace_back(rho * std::cos(phi), rho * std::sin(phi));
    }
  }
  if (uv.size() > geo::kMaxVertices) {
    ADD_FAILURE() << "sphere cap needs " << uv.size() << " vertices";
    return f;
  }
  t.vertex_count = static_cast<std::uint32_t>(uv.size());
  std::uint32_t k = 0;
  const auto add = [&](int a, int b, int c) {
    t.triangles[k++] = {static_cast<geo::VertexIndex>(a), static_cast<geo::VertexIndex>(b),
                        static_cast<geo::VertexIndex>(c)};
  };
  // Zip each pair of consecutive rings in angle order (counter-clockwise triangles in uv).
  const auto angle_of = [&](int idx) {
    const Vec2& q = uv[static_cast<std::size_t>(idx)];
    return std::atan2(q.y(), q.x());
  };
  for (int r = 0; r < rings; ++r) {
    const int s0 = ring_start[static_cast<std::size_t>(r)];
    const int n0 = ring_size[static_cast<std::size_t>(r)];
    const int s1 = ring_start[static_cast<std::size_t>(r + 1)];
    const int n1 = ring_size[static_cast<std::size_t>(r + 1)];
    if (n0 == 1) {
      for (int i = 0; i < n1; ++i) add(s0, s1 + i, s1 + (i + 1) % n1);
      continue;
    }
    // Unwrapped angles: inner ring from its first vertex, outer ring from the first vertex at or
    // after it, both over one full turn.
    const double a0 = angle_of(s0);
    const auto unwrap = [&](double a) {
      while (a < a0) a += 2 * pi;
      while (a >= a0 + 2 * pi) a -= 2 * pi;
      return a;
    };
    int j0 = 0;
    double first = 1e9;
    for (int q = 0; q < n1; ++q) {
      const double a = unwrap(angle_of(s1 + q));
      if (a < first) {
        first = a;
        j0 = q;
      }
    }
    const auto inner = [&](int i) { return s0 + i % n0; };
    const auto outer = [&](int q) { return s1 + (j0 + q) % n1; };
    const auto inner_angle = [&](int i) { return a0 + 2 * pi * i / n0; };
    const auto outer_angle = [&](int q) {
      return q == n1 ? first + 2 * pi : unwrap(angle_of(outer(q)));
    };
    int i = 0, q = 0;
    while (i < n0 || q < n1) {
      if (q < n1 && (i == n0 || outer_angle(q + 1) < inner_angle(i + 1))) {
        add(inner(i), outer(q), outer(q + 1));
        ++q;
      } else {
        add(inner(i), outer(q), inner(i + 1));
        ++i;
      }
    }
  }
  t.triangle_count = k;
  double longest = 0;
  for (std::uint32_t q = 0; q < k; ++q) {
    const auto& tri = t.triangles[q];
    for (int e = 0; e < 3; ++e) {
      longest = std::max(longest, (uv[tri[static_cast<std::size_t>(e)]] - uv[tri[static_cast<std::size_t>((e + 1) % 3)]]).norm());
    }
    t.principal_tangent_scs[q] = Vec2::UnitX();
  }
  if (max_edge) *max_edge = longest;
  for (std::size_t v = 0; v < uv.size(); ++v) {
    t.uv_scs[v] = uv[v];
    f->state.uv_dcs[v] = uv[v];
    const double rho = uv[v].norm();
    const double phi = std::atan2(uv[v].y(), uv[v].x());
    const double th = rho / R;
    const Vec3 n(std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th));
    f->state.normal[v] = n;
    f->state.position[v] = center + R * n;
  }
  t.seed_vertex = 0;
  f->state.vertex_count = t.vertex_count;
  f->finalize();
  return f;
}

}  // namespace imp::test
