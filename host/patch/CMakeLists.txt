# The surface patch: selection once per session, topology (SCS, Group B tangents), per-frame
# state (positions, normals, DCS).
imp_library(imp_patch
  SOURCES patch_config.cpp curvature.cpp surface_patch.cpp
  DEPS imp_dem imp_surface imp_geometry imp_config Eigen3::Eigen)
