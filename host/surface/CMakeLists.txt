# Surface meshes: the indexed triangle mesh type, OFF/PLY/OBJ readers, validation, vertex
# normals and a clean sphere-cap triangulation.
imp_library(imp_surface
  SOURCES mesh_io.cpp mesh_check.cpp vertex_normals.cpp fitted_normals.cpp sphere_cap.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS imp_dem)  # fitted_normals.cpp: dem::MeshAdjacency
