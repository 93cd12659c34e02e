# Point cloud: back-projection of masked depth, contour weights, voxel filter, statistical outlier
# removal, base-frame transform. PCL and OpenCV stay inside point_cloud.cpp.
imp_library(imp_host_pointcloud
  SOURCES point_cloud.cpp
  DEPS imp_host_camera imp_config Eigen3::Eigen
  PRIVATE_DEPS pcl_filters pcl_search pcl_kdtree pcl_common opencv_core opencv_imgproc)
