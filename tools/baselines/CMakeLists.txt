# Baselines of the paper's Table I: DVP / DVPO, the direct visual planner (pure, no I/O).
imp_library(imp_baselines SOURCES direct_visual_planner.cpp DEPS imp_host_pointcloud Eigen3::Eigen)
