# Baselines of the paper's Table I: DVP / DVPO, the direct visual planner (pure, no I/O).
# Only host/pointcloud/point_cloud.hpp (a plain struct) is used, so the PCL-backed
# imp_host_pointcloud library is not linked.
imp_library(imp_baselines SOURCES direct_visual_planner.cpp DEPS Eigen3::Eigen)
