// Linear static equilibrium K u = f with per-node constraints, on the CorotationalModel's
// stiffness at rest (R = I): the reference solver of the patch and Lamé tests, and a tool for
// checking material parameters. Host code: allocates, may throw.
#pragma once

#include <span>
#include <vector>

#include "host/fem/corotational_model.hpp"
#include "host/fem/pcg_solver.hpp"

namespace imp::host::fem {

struct StaticProblem {
  std::vector<Vec3> force_n;        ///< external nodal forces [N], one per node
  /// Per node: projector onto the free directions (I free, 0 fixed, I − nnᵀ sliding on a plane
  /// of normal n). Empty = all free.
  std::vector<Mat3> free_directions;
  /// Displacement imposed along the constrained directions (its free part is ignored) [m].
  /// Empty = zero.
  std::vector<Vec3> imposed_displacement_m;
};

struct StaticSolution {
  std::vector<Vec3> displacement_m;
  CgResult cg;
};

/// Solves the linear static problem on `model`'s rest stiffness (rotations reset to I). Throws
/// std::invalid_argument when vector sizes do not match the node count.
[[nodiscard]] StaticSolution solve_linear_static(CorotationalModel& model,
                                                 const StaticProblem& problem,
                                                 const CgSettings& settings);

}  // namespace imp::host::fem
