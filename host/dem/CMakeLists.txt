# The Discrete Exponential Map: CSR adjacency, the map itself and the seed-frame carrier.
imp_library(imp_dem
  SOURCES mesh_adjacency.cpp discrete_exponential_map.cpp seed_frame.cpp
  DEPS Eigen3::Eigen)
