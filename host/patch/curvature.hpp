// Per-triangle principal curvatures and directions of a triangle mesh with vertex normals, for
// the Group B reference tangents (paper Sec. IV-C, Fig. 4c: "principal directions ... calculated
// locally from the reference surface at the time frame the SCS was captured").
//
// Method (after Rusinkiewicz 2004, "Estimating curvatures and their derivatives on triangle
// meshes"): on each face, the second fundamental form II is the least-squares fit of
// II·e = Δn over its three edges e (Δn the difference of the vertex normals along the edge),
// in an orthonormal frame of the face plane. The face tensors are averaged (area-weighted, each
// projected into the vertex's tangent plane) at the vertices, and each face then takes the mean
// of its three vertex tensors, projected into its plane — a one-ring smoothing that keeps noisy
// normals from scattering the directions.
//
// Sign convention: with outward normals, a convex surface has positive curvature (a sphere of
// radius R: k_max = k_min = 1/R).
//
// Configuration-time code: allocates.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace imp::host {

struct FaceCurvature {
  double k_max = 0.0;  ///< larger principal curvature [1/m]
  double k_min = 0.0;  ///< smaller principal curvature [1/m]
  /// Unit direction of k_max in the face plane (same frame as the positions). Defined up to
  /// sign; arbitrary (but unit) where k_max == k_min.
  Eigen::Vector3d direction_max = Eigen::Vector3d::UnitX();
};

/// @pre normals are unit, positions.size() == normals.size(), indices in range, no degenerate
///      face (check_surface_mesh()).
[[nodiscard]] std::vector<FaceCurvature> estimate_face_curvatures(
    std::span<const Eigen::Vector3d> positions, std::span<const std::array<int, 3>> triangles,
    std::span<const Eigen::Vector3d> normals);

}  // namespace imp::host
