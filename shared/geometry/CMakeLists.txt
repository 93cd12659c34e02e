# Canonical-space geometry: mesh model, patch index, active-triangle lookup, maps, tool frame,
# inverse map. Pure, allocation-free on every query path.
imp_library(imp_geometry
  SOURCES mesh_model.cpp patch_index.cpp active_triangle.cpp surface_map.cpp inverse_map.cpp
  DEPS imp_protocol Eigen3::Eigen)
