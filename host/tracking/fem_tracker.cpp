#include "host/tracking/fem_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/SVD>

#include "host/dem/mesh_adjacency.hpp"
#include "host/fem/corotational_model.hpp"
#include "host/fem/pcg_solver.hpp"
#include "host/tracking/depth_render.hpp"
#include "host/tracking/hash_grid.hpp"
#include "shared/rt/work_sharing.hpp"

namespace imp::host {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

void bind(config::Section& s, FemTrackerConfig& c) {
  s.number("young_modulus", c.young_modulus_pa, {1.0, 1e9}, "Pa", "Young's modulus E");
  s.number("poisson_ratio", c.poisson_ratio, {-0.99, 0.49}, "", "Poisson ratio");
  s.number("density", c.density_kg_m3, {1.0, 1e5}, "kg/m^3", "density (lumped mass)");
  s.number("mass_damping", c.mass_damping_1ps, {0.0, 1e4}, "1/s", "Rayleigh damping alpha");
  s.number("stiffness_damping", c.stiffness_damping_s, {0.0, 10.0}, "s", "Rayleigh damping beta");
  s.number("time_step", c.time_step_s, {1e-4, 1.0}, "s",
           "integration step h (when frame times are not used or implausible)");
  s.boolean("use_capture_times", c.use_capture_times,
            "use the capture time difference as h when it lies in [h/4, 4h]");
  s.number("data_stiffness", c.data_stiffness_n_pm, {0.0, 1e7}, "N/m",
           "spring constant pulling a fully weighted visible vertex onto the cloud");
  s.number("cloud_to_mesh_weight", c.cloud_to_mesh_weight, {0.0, 10.0}, "",
           "weight of the point -> nearest vertex correspondences relative to vertex -> points");
  s.number("vertex_neighbourhood", c.vertex_neighbourhood_m, {1e-4, 0.1}, "m",
           "tangential radius of the points that make a vertex's point-to-plane target");
  s.boolean("curvature_correction", c.curvature_correction,
            "read the points' normal offsets against the rest shape's curvature at the vertex "
            "(off: against its tangent plane, which sinks convex surfaces by the points' sag)");
  s.integer_as("min_support_points", c.min_support_points, {1, 1000},
               "a vertex needs this many points around it (within vertex_neighbourhood and the "
               "gate) to get a data term");
  s.number("max_correspondence", c.max_correspondence_m, {1e-3, 0.5}, "m",
           "correspondences longer than this are never used");
  s.number("gate_sigmas", c.gate_sigmas, {0.5, 100.0}, "",
           "outlier gate in robust standard deviations of the residuals");
  s.number("min_gate", c.min_gate_m, {1e-5, 0.5}, "m", "smallest outlier gate");
  s.boolean("adapt_rest_scale", c.adapt_rest_scale,
            "fit a uniform growth of the rest shape to the visible data every update");
  s.number("max_rest_scale", c.max_rest_scale, {1.0, 10.0}, "",
           "the rest-shape growth stays within [1/max_rest_scale, max_rest_scale]");
  s.integer_as("iterations", c.iterations, {1, 50}, "correspondence + Newton updates per frame");
  s.integer_as("cg_max_iterations", c.cg_max_iterations, {1, 10000}, "CG iterations per update");
  s.number("cg_tolerance", c.cg_tolerance, {1e-12, 0.5}, "", "CG relative residual");
  s.integer_as("threads", c.threads, {1, 16},
               "threads sharing the FEM's element loops and matrix products (1: the tracking "
               "thread alone; the results are identical for any value)");
  s.integer_as("render_downsample", c.render_downsample, {1, 32},
               "z-buffer resolution = camera resolution / this");
  s.number("self_occlusion_tolerance", c.self_occlusion_tolerance_m, {0.0, 0.1}, "m",
           "a vertex farther than its z-buffer depth by more than this is hidden by the mesh");
  s.number("occlusion_tolerance", c.occlusion_tolerance_m, {0.0, 1.0}, "m",
           "observed depth nearer than a vertex by more than this hides the vertex");
  s.number("min_view_cosine", c.min_view_cosine, {0.0, 1.0}, "",
           "vertices seen at a grazing angle (cosine below this) get no data term");
  s.integer_as("rigid_iterations", c.rigid_iterations, {0, 200},
               "ICP iterations of the rigid pre-registration");
  s.boolean("register_rotation", c.register_rotation,
            "the pre-registration also fits the rotation (off: translation only, for shapes "
            "like the hemisphere whose visible part does not fix it)");
  s.number("lost_residual", c.lost_residual_m, {1e-5, 1.0}, "m",
           "residual RMS above which a frame counts as bad");
  s.number("min_visible_fraction", c.min_visible_fraction, {0.0, 1.0}, "",
           "visible fraction below which a frame counts as bad");
  s.integer_as("lost_after_frames", c.lost_after_frames, {1, 10000},
               "bad frames in a row after which the track is lost and re-registered");
  if (s.reading() && c.min_gate_m > c.max_correspondence_m) {
    s.fail("min_gate", "must not exceed max_correspondence");
  }
}

std::string_view to_string(TrackStatus s) {
  switch (s) {
    case TrackStatus::kTracked:
      return "tracked";
    case TrackStatus::kRegistered:
      return "registered";
    case TrackStatus::kNoData:
      return "no_data";
    case TrackStatus::kBadInput:
      return "bad_input";
    case TrackStatus::kLost:
      return "lost";
  }
  return "unknown";
}

namespace {

constexpr double kNearM = 0.01;         // z-buffer near plane [m]
constexpr int kRotationIterations = 3;  // Müller iterations per update (warm-started)
constexpr double kRotationTolerance = 1e-7;
// Bound of the measured normal curvature [1/m] (radius ≥ 1 cm): a folded or degenerate 1-ring
// must not turn the sag correction into a large offset.
constexpr double kMaxCurvature1pm = 100.0;

void check_config(const FemTrackerConfig& c) {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("FEM tracker configuration: " + what);
  };
  if (!(c.time_step_s > 0.0)) bad("time_step must be > 0");
  if (!(c.data_stiffness_n_pm >= 0.0)) bad("data_stiffness must be >= 0");
  if (!(c.vertex_neighbourhood_m > 0.0)) bad("vertex_neighbourhood must be > 0");
  if (!(c.max_correspondence_m > 0.0)) bad("max_correspondence must be > 0");
  if (!(c.min_gate_m > 0.0) || c.min_gate_m > c.max_correspondence_m)
    bad("min_gate must be in (0, max_correspondence]");
  if (c.iterations < 1 || c.cg_max_iterations < 1) bad("iterations must be >= 1");
  if (c.render_downsample < 1) bad("render_downsample must be >= 1");
  if (!(c.mass_damping_1ps >= 0.0) || !(c.stiffness_damping_s >= 0.0)) bad("damping must be >= 0");
  if (c.lost_after_frames < 1) bad("lost_after_frames must be >= 1");
  if (!(c.max_rest_scale >= 1.0)) bad("max_rest_scale must be >= 1");
}

/// Median of `v` (reorders it); 0 for an empty span.
double median(std::span<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// Weighted least-squares rigid transform taking src onto dst (Kabsch / Umeyama, no scale).
bool fit_rigid(std::span<const Vec3> src, std::span<const Vec3> dst, std::span<const double> w,
               Eigen::Isometry3d& out) {
  double sw = 0.0;
  Vec3 cs = Vec3::Zero();
  Vec3 cd = Vec3::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    sw += w[i];
    cs += w[i] * src[i];
    cd += w[i] * dst[i];
  }
  if (!(sw > 0.0) || src.size() < 3) return false;
  cs /= sw;
  cd /= sw;
  Mat3 h = Mat3::Zero();
  for (std::size_t i = 0; i < src.size(); ++i)
    h += w[i] * (src[i] - cs) * (dst[i] - cd).transpose();
  const Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 d = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  const Mat3 r = svd.matrixV() * d * svd.matrixU().transpose();
  if (!r.allFinite()) return false;
  out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = cd - r * cs;
  return true;
}

}  // namespace

struct FemTracker::Impl {
  FemTrackerConfig cfg;
  TetMesh rest;
  fem::CorotationalModel model;
  SurfaceMesh surface;  // output surface, fixed base faces excluded
  SurfaceMesh render;   // all boundary faces, for the z-buffer
  Eigen::Isometry3d T_base_mesh = Eigen::Isometry3d::Identity();
  bool need_registration = true;
  int bad_frames = 0;
  std::int64_t last_capture_ns = 0;
  bool has_last_capture = false;

  // State, one entry per node.
  std::vector<Vec3> x, x_prev, v, u, normals, rhs, tmp;
  std::vector<Mat3> filter;
  std::vector<std::uint8_t> fixed;
  // Data term per node: K_d block, and the force f_d = K_d (target offset).
  std::vector<Mat3> kd;
  std::vector<Vec3> fd;
  // Per surface vertex.
  std::vector<std::uint8_t> vis;
  std::vector<Vec3> plane_point, plane_normal;  // vertex → cloud targets (for the residual)
  std::vector<std::uint8_t> has_plane, point_to_point;
  std::vector<double> target_weight;
  std::vector<double> c2m_sum, c2m_weight;
  // The rest shape's normal curvature at each surface vertex (measure_rest_curvature()).
  std::vector<double> rest_curvature;
  // Cloud, as doubles, valid points only.
  std::vector<Vec3> pts;
  std::vector<double> pw;
  std::vector<double> scratch;
  std::vector<int> pair_vertex;  // point → vertex pairs of the cloud → mesh direction
  std::vector<double> pair_dn;
  tracking::HashGrid cloud_grid, vertex_grid;
  std::vector<Vec3> vertex_pos;  // surface vertex positions (for the vertex grid)
  // Visibility.
  tracking::ReducedCamera cam;
  std::vector<float> zbuf, observed;
  std::vector<std::uint8_t> coverage;
  // Rigid registration pairs.
  std::vector<Vec3> reg_src, reg_dst;
  std::vector<double> reg_w;

  fem::BlockSparseMatrix k_el, a;
  fem::PcgSolver cg;
  std::unique_ptr<rt::WorkSharing> ws;  // the FEM loops' helpers (none when cfg.threads is 1)
  TrackedFrame out;

  Impl(const TetMesh& mesh, const Eigen::Isometry3d& pose, const FemTrackerConfig& c)
      : cfg(c),
        rest(mesh),
        model(mesh, {.young_modulus_pa = c.young_modulus_pa,
                     .poisson_ratio = c.poisson_ratio,
                     .density_kg_m3 = c.density_kg_m3}),
        surface(extract_surface(mesh, {.exclude_fixed_base = true})),
        render(extract_surface(mesh)) {
    if (!pose.matrix().allFinite()) {
      throw std::invalid_argument("FEM tracker: T_base_mesh is not finite");
    }
    if (c.threads < 1 || c.threads > 16) {
      throw std::invalid_argument("FEM tracker: threads must be in 1..16, got " +
                                  std::to_string(c.threads));
    }
    if (c.threads > 1) {
      ws = std::make_unique<rt::WorkSharing>(c.threads - 1);
      model.set_work_sharing(ws.get());
      cg.set_work_sharing(ws.get());
    }
    const std::size_t n = mesh.node_count();
    fixed.assign(n, 0);
    if (mesh.fixed.size() == n) fixed = mesh.fixed;
    x.assign(n, Vec3::Zero());
    x_prev = v = u = normals = rhs = tmp = fd = x;
    kd.assign(n, Mat3::Zero());
    filter.assign(n, Mat3::Identity());
    for (std::size_t i = 0; i < n; ++i) {
      if (fixed[i] != 0) filter[i].setZero();
    }
    const std::size_t m = surface.vertex_count();
    vis.assign(m, 0);
    plane_point.assign(m, Vec3::Zero());
    plane_normal = vertex_pos = plane_point;
    has_plane.assign(m, 0);
    point_to_point.assign(m, 0);
    target_weight.assign(m, 0.0);
    c2m_sum.assign(m, 0.0);
    c2m_weight.assign(m, 0.0);
    rest_curvature.assign(m, 0.0);
    measure_rest_curvature();
    k_el = model.pattern();
    a = model.pattern();
    cg.resize(n);
    out.positions_m.assign(m, Vec3::Zero());
    out.normals.assign(m, Vec3::Zero());
    out.visible.assign(m, 0);
    reset(pose);
  }

  void reset(const Eigen::Isometry3d& pose) {
    T_base_mesh = pose;
    model.set_rest_scale(1.0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = pose * rest.nodes[i];
      x_prev[i] = x[i];
      v[i].setZero();
      u[i].setZero();
    }
    model.reset_rotations();
    (void)model.update_rotations(x, 60, 1e-12);
    compute_vertex_normals(x, surface, normals);
    need_registration = true;
    bad_frames = 0;
  }

  /// Normal curvature of the rest shape at every surface vertex, isotropic least squares over
  /// its 1-ring: neighbour j at tangential distance tⱼ and normal offset dnⱼ fits dn = −κt²/2,
  /// κ = −2 Σ dnⱼtⱼ² / Σ tⱼ⁴ (positive on a convex surface, 1/R on a sphere). Measured once on
  /// the rest shape, not on the tracked one: a vertex above its neighbours would read a larger
  /// curvature there, which would lift its targets and feed its own noise back.
  void measure_rest_curvature() {
    std::vector<Vec3> rest_normals(rest.nodes.size(), Vec3::Zero());
    compute_vertex_normals(rest.nodes, surface, rest_normals);
    const TriangleMesh compact = to_triangle_mesh(rest.nodes, surface);  // vertex s = node s
    const dem::MeshAdjacency rings(compact.vertices.size(), compact.triangles);
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      rest_curvature[s] = 0.0;
      const Vec3& ni = rest_normals[static_cast<std::size_t>(surface.vertex_nodes[s])];
      double num = 0.0, den = 0.0;
      for (const std::int32_t j : rings.neighbours(s)) {
        const Vec3 d = compact.vertices[static_cast<std::size_t>(j)] - compact.vertices[s];
        const double dn = d.dot(ni);
        const double t2 = d.squaredNorm() - dn * dn;
        num += dn * t2;
        den += t2 * t2;
      }
      if (den > 0.0 && std::isfinite(num / den))
        rest_curvature[s] = std::clamp(-2.0 * num / den, -kMaxCurvature1pm, kMaxCurvature1pm);
    }
  }

  /// Curvature of vertex s now: the rest shape's, grown with the rest scale (0 when the
  /// correction is off).
  [[nodiscard]] double curvature(std::size_t s) const {
    return cfg.curvature_correction ? rest_curvature[s] / model.rest_scale() : 0.0;
  }

  [[nodiscard]] std::size_t free_vertex_count() const {
    std::size_t c = 0;
    for (int node : surface.vertex_nodes)
      c += fixed[static_cast<std::size_t>(node)] == 0 ? 1u : 0u;
    return c;
  }

  // ---- input ----
  bool load_cloud(const PointCloud& cloud) {
    const bool has_weights = !cloud.weights.empty();
    pts.clear();
    pw.clear();
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const Vec3 p = cloud.points[i].cast<double>();
      const double w = has_weights ? static_cast<double>(cloud.weights[i]) : 1.0;
      if (!p.allFinite() || !std::isfinite(w) || w < 0.0) {
        ++out.points_invalid;
        continue;
      }
      if (w == 0.0) continue;
      pts.push_back(p);
      pw.push_back(std::min(w, 1.0));
    }
    out.points_used = pts.size();
    return !pts.empty();
  }

  // ---- visibility ----
  void compute_visibility(bool use_observed) {
    tracking::render_depth(cam, x, render.triangles, kNearM, zbuf);
    std::fill(coverage.begin(), coverage.end(), 0);
    const Mat3 r = cam.T_camera_base.linear();
    const Vec3 t = cam.T_camera_base.translation();
    const auto project = [&](const Vec3& p_base, int& pu, int& pv, double& z) {
      const Vec3 p = r * p_base + t;
      z = p.z();
      if (!(z > kNearM)) return false;
      const double su = cam.fx * p.x() / z + cam.cx;
      const double sv = cam.fy * p.y() / z + cam.cy;
      if (!(su > -0.5) || !(sv > -0.5) || !(su < cam.width - 0.5) || !(sv < cam.height - 0.5))
        return false;
      pu = static_cast<int>(std::lround(su));
      pv = static_cast<int>(std::lround(sv));
      pu = std::clamp(pu, 0, cam.width - 1);
      pv = std::clamp(pv, 0, cam.height - 1);
      return true;
    };
    for (const Vec3& p : pts) {
      int pu = 0, pv = 0;
      double z = 0.0;
      if (project(p, pu, pv, z)) {
        coverage[static_cast<std::size_t>(pv) * static_cast<std::size_t>(cam.width) +
                 static_cast<std::size_t>(pu)] = 1;
      }
    }
    const Vec3 camera_origin = cam.T_camera_base.inverse(Eigen::Isometry).translation();
    out.visible_count = 0;
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
      vis[s] = 0;
      if (fixed[node] != 0) continue;
      int pu = 0, pv = 0;
      double z = 0.0;
      if (!project(x[node], pu, pv, z)) continue;
      const Vec3 to_camera = (camera_origin - x[node]).normalized();
      if (normals[node].dot(to_camera) < cfg.min_view_cosine) continue;
      const std::size_t w = static_cast<std::size_t>(cam.width);
      const std::size_t idx = static_cast<std::size_t>(pv) * w + static_cast<std::size_t>(pu);
      if (z > static_cast<double>(zbuf[idx]) + cfg.self_occlusion_tolerance_m) continue;
      bool covered = false;
      for (int dv = -1; dv <= 1 && !covered; ++dv) {
        for (int du = -1; du <= 1 && !covered; ++du) {
          const int qu = pu + du;
          const int qv = pv + dv;
          if (qu < 0 || qv < 0 || qu >= cam.width || qv >= cam.height) continue;
          covered = coverage[static_cast<std::size_t>(qv) * w + static_cast<std::size_t>(qu)] != 0;
        }
      }
      if (!covered) continue;
      if (use_observed && static_cast<double>(observed[idx]) < z - cfg.occlusion_tolerance_m)
        continue;
      vis[s] = 1;
      ++out.visible_count;
    }
  }

  // ---- correspondences ----
  /// Robust gate from the normal offsets of the visible vertices' nearest points (within
  /// `reach`): gate_sigmas robust standard deviations (1.4826 · median), at least min_gate.
  double vertex_gate(double reach) {
    const double reach2 = reach * reach;
    scratch.clear();
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      if (vis[s] == 0) continue;
      const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
      const Vec3& xi = x[node];
      double best = reach2;
      std::uint32_t best_j = 0;
      cloud_grid.for_each_near(xi, [&](std::uint32_t j) {
        const double d2 = (pts[j] - xi).squaredNorm();
        if (d2 < best) {
          best = d2;
          best_j = j;
        }
      });
      if (best < reach2) scratch.push_back(std::abs((pts[best_j] - xi).dot(normals[node])));
    }
    return std::clamp(cfg.gate_sigmas * 1.4826 * median(scratch), cfg.min_gate_m, reach);
  }

  /// Vertex → cloud targets of the visible vertices: the point-to-plane target (the Gaussian-
  /// weighted normal offset of the points around the vertex), or the nearest point when none
  /// lies close along the surface. Fills plane_point/plane_normal/has_plane/target_weight/
  /// point_to_point. Returns the accepted count; counts gated-out vertices as outliers.
  std::size_t vertex_targets(double gate, double reach, bool allow_nearest) {
    const double rho = cfg.vertex_neighbourhood_m;
    const double sigma2 = 0.25 * rho * rho;  // Gaussian of σ = ρ/2 on the tangential distance
    const double reach2 = reach * reach;
    std::size_t accepted = 0;
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      has_plane[s] = 0;
      if (vis[s] == 0) continue;
      const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
      const Vec3& xi = x[node];
      const Vec3& ni = normals[node];
      const double half_kappa = 0.5 * curvature(s);
      double sg = 0.0, sw = 0.0, swd = 0.0;
      int support = 0;
      double best = reach2;
      std::uint32_t best_j = 0;
      cloud_grid.for_each_near(xi, [&](std::uint32_t j) {
        const Vec3 d = pts[j] - xi;
        const double d2 = d.squaredNorm();
        if (d2 < best) {
          best = d2;
          best_j = j;
        }
        const double dn_plane = d.dot(ni);
        const double t2 = d2 - dn_plane * dn_plane;
        const double dn = dn_plane + half_kappa * t2;  // offset from the curved surface
        if (t2 > rho * rho || std::abs(dn) > gate) return;
        const double g = std::exp(-0.5 * t2 / sigma2);
        ++support;
        sg += g;
        sw += g * pw[j];
        swd += g * pw[j] * dn;
      });
      if (best >= reach2 || std::sqrt(best) > gate) {
        if (best < reach2) ++out.outliers_rejected;
        continue;
      }
      if (support >= cfg.min_support_points && sw > 1e-12) {
        // Weight: the Gaussian-weighted mean of the points' weights (contour fall-off).
        plane_point[s] = xi + (swd / sw) * ni;
        plane_normal[s] = ni;
        target_weight[s] = std::min(1.0, sw / sg);
        point_to_point[s] = 0;
      } else if (!allow_nearest) {
        continue;  // too few points around the vertex: no reliable data term
      } else {
        const Vec3 d = pts[best_j] - xi;
        plane_point[s] = pts[best_j];
        plane_normal[s] = d.norm() > 0.0 ? Vec3(d.normalized()) : ni;
        target_weight[s] = pw[best_j];
        point_to_point[s] = 1;
      }
      has_plane[s] = 1;
      ++accepted;
    }
    return accepted;
  }

  /// Growth of the rest shape about the mesh-frame origin that best explains the vertex → cloud
  /// targets (least squares along the normals, pose held): the active-deformation prior.
  void estimate_rest_scale() {
    const Mat3 r = T_base_mesh.linear();
    const Vec3 t = T_base_mesh.translation();
    double num = 0.0, den = 0.0;
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      if (has_plane[s] == 0 || point_to_point[s] != 0) continue;
      const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
      const Vec3& n = plane_normal[s];
      const double along = n.dot(r * rest.nodes[node]);
      num += target_weight[s] * along * n.dot(plane_point[s] - t);
      den += target_weight[s] * along * along;
    }
    if (!(den > 0.0)) return;
    const double lo = 1.0 / cfg.max_rest_scale;
    model.set_rest_scale(std::clamp(num / den, lo, cfg.max_rest_scale));
    place_fixed_nodes();
  }

  /// The fixed (base) nodes sit at their rest positions, T_base_mesh · (s · X): they follow the
  /// growth of the rest shape, and never move otherwise.
  void place_fixed_nodes() {
    const double scale = model.rest_scale();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (fixed[i] == 0) continue;
      x[i] = T_base_mesh * (scale * rest.nodes[i]);
      x_prev[i] = x[i];
      u[i].setZero();
    }
  }

  /// Fills kd/fd for the visible vertices at the current x. Returns accepted pairs.
  std::size_t build_data_term() {
    for (std::size_t i = 0; i < x.size(); ++i) {
      kd[i].setZero();
      fd[i].setZero();
    }
    const double reach = cfg.max_correspondence_m;
    const double reach2 = reach * reach;
    const double gate1 = vertex_gate(reach);
    std::size_t accepted = vertex_targets(gate1, reach, false);
    const double k = cfg.data_stiffness_n_pm;
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      if (has_plane[s] == 0) continue;
      const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
      const double kw = k * target_weight[s];
      const Vec3 d = plane_point[s] - x[node];
      if (point_to_point[s] != 0) {
        kd[node] += kw * Mat3::Identity();
        fd[node] += kw * d;
      } else {
        const Vec3& n = plane_normal[s];
        kd[node] += kw * n * n.transpose();
        fd[node] += kw * n.dot(d) * n;
      }
    }
    if (cfg.adapt_rest_scale) estimate_rest_scale();
    // Cloud → mesh: each point pulls its nearest visible vertex (normal residual gated).
    if (cfg.cloud_to_mesh_weight > 0.0 && accepted > 0) {
      for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
        vertex_pos[s] = x[static_cast<std::size_t>(surface.vertex_nodes[s])];
        c2m_sum[s] = 0.0;
        c2m_weight[s] = 0.0;
      }
      // Only vertices the cloud supports (a vertex → cloud target) take point → vertex pairs.
      vertex_grid.build(vertex_pos, reach, [&](std::size_t s) { return has_plane[s] != 0; });
      pair_vertex.resize(pts.size());
      pair_dn.resize(pts.size());
      scratch.clear();
      for (std::size_t j = 0; j < pts.size(); ++j) {
        double best = reach2;
        std::size_t best_s = 0;
        vertex_grid.for_each_near(pts[j], [&](std::uint32_t s) {
          const double d2 = (pts[j] - vertex_pos[s]).squaredNorm();
          if (d2 < best) {
            best = d2;
            best_s = s;
          }
        });
        pair_vertex[j] = best < reach2 ? static_cast<int>(best_s) : -1;
        if (pair_vertex[j] < 0) continue;
        // Normal offset from the curved surface through the vertex (measure_rest_curvature()).
        const Vec3 d = pts[j] - vertex_pos[best_s];
        const double dn =
            d.dot(normals[static_cast<std::size_t>(surface.vertex_nodes[best_s])]);
        pair_dn[j] = dn + 0.5 * curvature(best_s) * (d.squaredNorm() - dn * dn);
        scratch.push_back(std::abs(pair_dn[j]));
      }
      // Own robust gate: these normal offsets are tighter than the vertex → cloud distances.
      const double gate2 =
          std::clamp(cfg.gate_sigmas * 1.4826 * median(scratch), 0.5 * cfg.min_gate_m, gate1);
      for (std::size_t j = 0; j < pts.size(); ++j) {
        if (pair_vertex[j] < 0) continue;
        if (std::abs(pair_dn[j]) > gate2) {
          ++out.outliers_rejected;
          continue;
        }
        const auto vs = static_cast<std::size_t>(pair_vertex[j]);
        c2m_sum[vs] += pw[j] * pair_dn[j];
        c2m_weight[vs] += pw[j];
        ++accepted;
      }
      const double kc = cfg.data_stiffness_n_pm * cfg.cloud_to_mesh_weight;
      for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
        if (!(c2m_weight[s] > 0.0)) continue;
        const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
        // Along the vertex normal only: a tangential pull towards the centroid of the vertex's
        // points shears the mesh next to occlusion and silhouette edges (measured: +4 mm on
        // occluded vertices in the synthetic balloon test).
        const double kw = kc * std::min(1.0, c2m_weight[s]);
        const Vec3& n = normals[node];
        kd[node] += kw * n * n.transpose();
        fd[node] += kw * (c2m_sum[s] / c2m_weight[s]) * n;
      }
    }
    return accepted;
  }

  // ---- one Newton step of implicit Euler, unknown u = x_{n+1} − x_n ----
  int newton_step(double h) {
    (void)model.update_rotations(x, kRotationIterations, kRotationTolerance);
    k_el.set_zero();
    model.add_stiffness(k_el, 1.0);
    const double alpha = cfg.mass_damping_1ps;
    const double beta = cfg.stiffness_damping_s;
    // A = (1 + hα) M + (hβ + h²) K + h² K_d
    const double ks = h * beta + h * h;
    for (std::size_t b = 0; b < a.block_count(); ++b) {
      a.block(static_cast<int>(b)) = ks * k_el.block(static_cast<int>(b));
    }
    model.add_mass(a, 1.0 + h * alpha);
    for (std::size_t i = 0; i < x.size(); ++i) {
      a.block(a.diagonal_slot(i)) += h * h * kd[i];
    }
    // b = h M v_n + h² (f_el(x) + f_d + (K + K_d) u)
    for (auto& f : tmp)
      f.setZero();
    model.add_forces(x, tmp);  // f_el(x)
    k_el.multiply(u, rhs, ws.get());  // K u
    const auto mass = model.lumped_mass_kg();
    for (std::size_t i = 0; i < x.size(); ++i) {
      rhs[i] = h * mass[i] * v[i] + h * h * (tmp[i] + fd[i] + rhs[i] + kd[i] * u[i]);
    }
    const fem::CgResult r =
        cg.solve(a, rhs, u, filter,
                 {.max_iterations = cfg.cg_max_iterations, .relative_tolerance = cfg.cg_tolerance});
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!u[i].allFinite()) u[i].setZero();
      x[i] = x_prev[i] + u[i];
    }
    compute_vertex_normals(x, surface, normals);
    return r.iterations;
  }

  // ---- rigid pre-registration ----
  void register_rigid(bool use_observed) {
    Eigen::Isometry3d pose = T_base_mesh;
    const double scale = model.rest_scale();
    const double reach = 3.0 * cfg.max_correspondence_m;
    cloud_grid.build(pts, reach, [](std::size_t) { return true; });
    for (int it = 0; it < cfg.rigid_iterations; ++it) {
      for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = pose * (scale * rest.nodes[i]);
      compute_vertex_normals(x, surface, normals);
      compute_visibility(use_observed);
      reg_src.clear();
      reg_dst.clear();
      reg_w.clear();
      scratch.clear();
      (void)vertex_targets(reach, reach, true);
      for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
        if (has_plane[s] == 0) continue;
        const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
        reg_src.push_back(scale * rest.nodes[node]);
        reg_dst.push_back(plane_point[s]);
        reg_w.push_back(target_weight[s]);
        scratch.push_back((plane_point[s] - x[node]).norm());
      }
      if (reg_src.size() < 6) break;
      // Trim: pairs beyond 2.5 median distances (and the minimum gate) are outliers.
      const double trim = std::max(cfg.min_gate_m, 2.5 * median(scratch));
      for (std::size_t k = 0; k < reg_src.size(); ++k) {
        if ((reg_dst[k] - pose * reg_src[k]).norm() > trim) reg_w[k] = 0.0;
      }
      Eigen::Isometry3d fitted = pose;
      if (cfg.register_rotation) {
        if (!fit_rigid(reg_src, reg_dst, reg_w, fitted)) break;
      } else {
        // Translation only: t = weighted mean of (dst − R src) with R held.
        double sw = 0.0;
        Vec3 sum = Vec3::Zero();
        for (std::size_t k = 0; k < reg_src.size(); ++k) {
          sw += reg_w[k];
          sum += reg_w[k] * (reg_dst[k] - pose.linear() * reg_src[k]);
        }
        if (!(sw > 0.0)) break;
        fitted.translation() = sum / sw;
      }
      const double change = (fitted.matrix() - pose.matrix()).norm();
      pose = fitted;
      if (change < 1e-7) break;
    }
    T_base_mesh = pose;
    model.set_rest_scale(1.0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = pose * rest.nodes[i];
      x_prev[i] = x[i];
      v[i].setZero();
      u[i].setZero();
    }
    model.reset_rotations();
    (void)model.update_rotations(x, 60, 1e-12);
    compute_vertex_normals(x, surface, normals);
  }

  double residual_rms() const {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      if (has_plane[s] == 0) continue;
      const double r = plane_normal[s].dot(plane_point[s] -
                                           x[static_cast<std::size_t>(surface.vertex_nodes[s])]);
      sum += r * r;
      ++n;
    }
    return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  }

  void write_output() {
    out.visible_count = 0;
    for (std::size_t s = 0; s < surface.vertex_count(); ++s) {
      const auto node = static_cast<std::size_t>(surface.vertex_nodes[s]);
      out.positions_m[s] = x[node];
      out.normals[s] = normals[node];
      // Visible = seen by the camera and supported by the cloud: it had a data term.
      out.visible[s] = has_plane[s];
      out.visible_count += has_plane[s];
    }
    const std::size_t free = free_vertex_count();
    out.visible_fraction =
        free > 0 ? static_cast<double>(out.visible_count) / static_cast<double>(free) : 0.0;
  }

  const TrackedFrame& track(const PointCloud& cloud, const CameraModel& camera,
                            std::span<const std::uint16_t> depth) {
    const auto start = std::chrono::steady_clock::now();
    const auto finish = [&]() -> const TrackedFrame& {
      out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return out;
    };
    out.capture_time_ns = cloud.capture_time_ns;
    out.points_used = out.points_invalid = out.correspondences = out.outliers_rejected = 0;
    out.iterations = out.cg_iterations = 0;
    out.residual_rms_m = 0.0;
    const std::size_t full_pixels = static_cast<std::size_t>(std::max(camera.intrinsics.width, 0)) *
                                    static_cast<std::size_t>(std::max(camera.intrinsics.height, 0));
    const bool use_observed = !depth.empty();
    if (!make_reduced_camera(camera, cfg.render_downsample, cam) ||
        (!cloud.weights.empty() && cloud.weights.size() != cloud.points.size()) ||
        (use_observed && depth.size() != full_pixels) || !(camera.depth_unit_m > 0.0) ||
        cam.pixel_count() > (1u << 24)) {
      out.status = TrackStatus::kBadInput;
      return finish();
    }
    zbuf.resize(cam.pixel_count());
    coverage.resize(cam.pixel_count());
    observed.resize(cam.pixel_count());
    if (use_observed) {
      tracking::reduce_observed_depth(cam, camera.intrinsics.width, camera.intrinsics.height, depth,
                                      camera.depth_unit_m, observed);
    }
    double h = cfg.time_step_s;
    if (cfg.use_capture_times && has_last_capture) {
      const double dt = 1e-9 * static_cast<double>(cloud.capture_time_ns - last_capture_ns);
      if (dt >= 0.25 * h && dt <= 4.0 * h) h = dt;
    }
    last_capture_ns = cloud.capture_time_ns;
    has_last_capture = true;

    const bool have_points = load_cloud(cloud);
    bool registered = false;
    if (have_points && need_registration) {
      register_rigid(use_observed);
      need_registration = false;
      registered = true;
    }
    // Prediction from the previous motion: x̃ = x_n + h v_n (u's initial guess).
    for (std::size_t i = 0; i < x.size(); ++i) {
      x_prev[i] = x[i];
      u[i] = fixed[i] != 0 ? Vec3::Zero() : Vec3(h * v[i]);
      x[i] = x_prev[i] + u[i];
    }
    compute_vertex_normals(x, surface, normals);
    if (have_points) {
      cloud_grid.build(pts, cfg.max_correspondence_m, [](std::size_t) { return true; });
      for (int it = 0; it < cfg.iterations; ++it) {
        compute_visibility(use_observed);
        out.outliers_rejected = 0;
        out.correspondences = build_data_term();
        out.cg_iterations += newton_step(h);
        ++out.iterations;
      }
      out.residual_rms_m = residual_rms();
    } else {
      std::fill(vis.begin(), vis.end(), 0);
      std::fill(has_plane.begin(), has_plane.end(), 0);
      out.visible_count = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        kd[i].setZero();
        fd[i].setZero();
      }
      out.cg_iterations += newton_step(h);
      out.iterations = 1;
    }
    for (std::size_t i = 0; i < x.size(); ++i)
      v[i] = u[i] / h;
    out.rest_scale = model.rest_scale();
    write_output();

    const bool bad = !have_points || out.visible_count == 0 ||
                     out.visible_fraction < cfg.min_visible_fraction ||
                     out.residual_rms_m > cfg.lost_residual_m;
    bad_frames = bad ? bad_frames + 1 : 0;
    if (bad_frames >= cfg.lost_after_frames) {
      need_registration = true;
      bad_frames = 0;
      // Restart from the rest shape at the last rigid pose when the data comes back.
      for (std::size_t i = 0; i < v.size(); ++i)
        v[i].setZero();
      out.status = TrackStatus::kLost;
    } else if (!have_points || out.visible_count == 0) {
      out.status = TrackStatus::kNoData;
    } else {
      out.status = registered ? TrackStatus::kRegistered : TrackStatus::kTracked;
    }
    return finish();
  }
};

FemTracker::FemTracker(const TetMesh& mesh, const Eigen::Isometry3d& T_base_mesh,
                       const FemTrackerConfig& config) {
  check_config(config);
  impl_ = std::make_unique<Impl>(mesh, T_base_mesh, config);
}
FemTracker::~FemTracker() = default;
FemTracker::FemTracker(FemTracker&&) noexcept = default;
FemTracker& FemTracker::operator=(FemTracker&&) noexcept = default;

const TrackedFrame& FemTracker::track(const PointCloud& cloud, const CameraModel& camera,
                                      std::span<const std::uint16_t> depth) {
  return impl_->track(cloud, camera, depth);
}
void FemTracker::reset(const Eigen::Isometry3d& T_base_mesh) {
  impl_->reset(T_base_mesh);
}
const SurfaceMesh& FemTracker::surface() const {
  return impl_->surface;
}
std::span<const Eigen::Vector3d> FemTracker::node_positions() const {
  return impl_->x;
}
const TrackedFrame& FemTracker::last() const {
  return impl_->out;
}
const Eigen::Isometry3d& FemTracker::T_base_mesh() const {
  return impl_->T_base_mesh;
}
const FemTrackerConfig& FemTracker::config() const {
  return impl_->cfg;
}
std::size_t FemTracker::tet_count() const {
  return impl_->model.tet_count();
}
std::size_t FemTracker::node_count() const {
  return impl_->model.node_count();
}

}  // namespace imp::host
