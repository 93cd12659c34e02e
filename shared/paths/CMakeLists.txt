# Canonical-space paths: segments sampled by time, the usual shapes, the keep-out planner.
imp_library(imp_paths SOURCES path.cpp path_builders.cpp DEPS imp_geometry)
