# The FEM deformation tracker: rigid pre-registration, z-buffer visibility, two-way
# correspondences, implicit Euler on the co-rotational model (host/fem).
imp_library(imp_fem_tracker
  SOURCES depth_render.cpp fem_tracker.cpp
  DEPS imp_dem imp_fem imp_tetmesh imp_host_camera imp_host_pointcloud imp_config Eigen3::Eigen)
