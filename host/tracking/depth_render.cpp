#include "host/tracking/depth_render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imp::host::tracking {

bool make_reduced_camera(const CameraModel& camera, int downsample, ReducedCamera& out) {
  const PinholeIntrinsics& k = camera.intrinsics;
  if (downsample < 1 || k.width < 1 || k.height < 1 || !(k.fx > 0.0) || !(k.fy > 0.0) ||
      !std::isfinite(k.fx) || !std::isfinite(k.fy) || !std::isfinite(k.cx) ||
      !std::isfinite(k.cy) || !camera.T_base_camera.matrix().allFinite()) {
    return false;
  }
  out.downsample = downsample;
  out.width = (k.width + downsample - 1) / downsample;
  out.height = (k.height + downsample - 1) / downsample;
  const double s = 1.0 / downsample;
  // Full-resolution pixel centres are integers; reduced pixel u covers [u·ds − ½, (u+1)·ds − ½).
  out.fx = k.fx * s;
  out.fy = k.fy * s;
  out.cx = (k.cx + 0.5) * s - 0.5;
  out.cy = (k.cy + 0.5) * s - 0.5;
  out.T_camera_base = camera.T_base_camera.inverse(Eigen::Isometry);
  return true;
}

void render_depth(const ReducedCamera& camera, std::span<const Eigen::Vector3d> nodes,
                  std::span<const std::array<int, 3>> triangles, double near_m,
                  std::span<float> zbuffer) {
  std::fill(zbuffer.begin(), zbuffer.end(), std::numeric_limits<float>::infinity());
  const Eigen::Matrix3d r = camera.T_camera_base.linear();
  const Eigen::Vector3d t = camera.T_camera_base.translation();
  for (const auto& tri : triangles) {
    // Screen coordinates (u, v) and inverse depth, which is affine in screen space.
    double su[3], sv[3], iz[3];
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d p =
          r * nodes[static_cast<std::size_t>(tri[static_cast<std::size_t>(c)])] + t;
      if (!(p.z() > near_m)) {
        ok = false;
        break;
      }
      iz[c] = 1.0 / p.z();
      su[c] = camera.fx * p.x() * iz[c] + camera.cx;
      sv[c] = camera.fy * p.y() * iz[c] + camera.cy;
    }
    if (!ok) continue;
    const double area = (su[1] - su[0]) * (sv[2] - sv[0]) - (su[2] - su[0]) * (sv[1] - sv[0]);
    if (!(std::abs(area) > 1e-12)) continue;
    const double u_lo = std::max(0.0, std::ceil(std::min({su[0], su[1], su[2]})));
    const double u_hi = std::min(camera.width - 1.0, std::floor(std::max({su[0], su[1], su[2]})));
    const double v_lo = std::max(0.0, std::ceil(std::min({sv[0], sv[1], sv[2]})));
    const double v_hi = std::min(camera.height - 1.0, std::floor(std::max({sv[0], sv[1], sv[2]})));
    if (u_lo > u_hi || v_lo > v_hi) continue;
    const double inv_area = 1.0 / area;
    for (int v = static_cast<int>(v_lo); v <= static_cast<int>(v_hi); ++v) {
      for (int u = static_cast<int>(u_lo); u <= static_cast<int>(u_hi); ++u) {
        // Barycentric coordinates of the pixel centre (u, v).
        const double b0 = ((su[1] - u) * (sv[2] - v) - (su[2] - u) * (sv[1] - v)) * inv_area;
        const double b1 = ((su[2] - u) * (sv[0] - v) - (su[0] - u) * (sv[2] - v)) * inv_area;
        const double b2 = 1.0 - b0 - b1;
        if (b0 < 0.0 || b1 < 0.0 || b2 < 0.0) continue;
        const auto z = static_cast<float>(1.0 / (b0 * iz[0] + b1 * iz[1] + b2 * iz[2]));
        float& cell = zbuffer[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera.width) +
                              static_cast<std::size_t>(u)];
        cell = std::min(cell, z);
      }
    }
  }
}

void reduce_observed_depth(const ReducedCamera& camera, int full_width, int full_height,
                           std::span<const std::uint16_t> depth, double depth_unit_m,
                           std::span<float> reduced) {
  std::fill(reduced.begin(), reduced.end(), std::numeric_limits<float>::infinity());
  const int ds = camera.downsample;
  for (int y = 0; y < full_height; ++y) {
    const std::size_t row =
        static_cast<std::size_t>(y / ds) * static_cast<std::size_t>(camera.width);
    const std::uint16_t* line =
        depth.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(full_width);
    for (int x = 0; x < full_width; ++x) {
      if (line[x] == 0) continue;
      float& cell = reduced[row + static_cast<std::size_t>(x / ds)];
      cell = std::min(cell, static_cast<float>(line[x] * depth_unit_m));
    }
  }
}

}  // namespace imp::host::tracking
