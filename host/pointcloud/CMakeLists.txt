# Point cloud: back-projection of masked depth, voxel filter, outliers, base-frame transform.
imp_library(imp_host_pointcloud DEPS Eigen3::Eigen)
