#include "host/fem/static_solver.hpp"

#include <stdexcept>
#include <string>

namespace imp::host::fem {

StaticSolution solve_linear_static(CorotationalModel& model, const StaticProblem& problem,
                                   const CgSettings& settings) {
  const std::size_t n = model.node_count();
  const auto check = [n](std::size_t size, const char* what, bool may_be_empty) {
    if (size != n && !(may_be_empty && size == 0)) {
      throw std::invalid_argument(std::string("solve_linear_static: ") + what + " has " +
                                  std::to_string(size) + " entries, the mesh " +
                                  std::to_string(n) + " nodes");
    }
  };
  check(problem.force_n.size(), "force_n", false);
  check(problem.free_directions.size(), "free_directions", true);
  check(problem.imposed_displacement_m.size(), "imposed_displacement_m", true);
  model.reset_rotations();
  BlockSparseMatrix k = model.pattern();
  k.set_zero();
  model.add_stiffness(k, 1.0);
  // u = ū + S Δ with ū the imposed part: solve S K S Δ = S (f − K ū).
  std::vector<Vec3> u_bar(n, Vec3::Zero());
  if (!problem.imposed_displacement_m.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const Mat3 constrained = problem.free_directions.empty()
                                   ? Mat3::Zero()
                                   : Mat3(Mat3::Identity() - problem.free_directions[i]);
      u_bar[i] = constrained * problem.imposed_displacement_m[i];
    }
  }
  std::vector<Vec3> rhs(n);
  k.multiply(u_bar, rhs);
  for (std::size_t i = 0; i < n; ++i) rhs[i] = problem.force_n[i] - rhs[i];
  StaticSolution out;
  out.displacement_m.assign(n, Vec3::Zero());
  PcgSolver cg(n);
  out.cg = cg.solve(k, rhs, out.displacement_m, problem.free_directions, settings);
  for (std::size_t i = 0; i < n; ++i) out.displacement_m[i] += u_bar[i];
  return out;
}

}  // namespace imp::host::fem
