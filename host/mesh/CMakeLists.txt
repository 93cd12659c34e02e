# Tetrahedral meshes: the TetMesh type, the built-in hemisphere and shell-octant meshers, TetGen
# and Gmsh file I/O, outer-surface extraction and vertex normals.
imp_library(imp_tetmesh
  SOURCES tet_mesh.cpp freudenthal.cpp hemisphere_mesher.cpp shell_sector_mesher.cpp
          mesh_files.cpp gmsh_format.cpp surface_extraction.cpp object_mesh.cpp
  DEPS imp_surface imp_config Eigen3::Eigen)
