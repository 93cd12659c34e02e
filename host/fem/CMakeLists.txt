# The FEM deformation tracker: co-rotational linear tetrahedra, implicit Euler with warm-started
# conjugate gradients, visibility by z-buffer, two-way correspondences with the point cloud.
imp_library(imp_fem
  SOURCES block_sparse_matrix.cpp pcg_solver.cpp corotational_model.cpp static_solver.cpp
  DEPS imp_tetmesh imp_config imp_host_camera imp_host_pointcloud imp_surface imp_rt Eigen3::Eigen)
