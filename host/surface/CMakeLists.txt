# Surface meshes: the indexed triangle mesh type and OFF/PLY/OBJ readers.
imp_library(imp_surface DEPS Eigen3::Eigen)
