# The control stage. imp_control: the geometrically consistent stiffness law (eq. 2–4) on top of
# the robot model; pure, allocation-free functions called once per control tick.
imp_library(imp_control SOURCES stiffness_law.cpp DEPS imp_robot imp_config Eigen3::Eigen)
