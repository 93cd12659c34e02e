# The control stage. imp_control: the geometrically consistent stiffness law (eq. 2–4) on top of
# the robot model; pure, allocation-free functions called once per control tick.
imp_library(imp_control SOURCES stiffness_law.cpp joint_friction.cpp DEPS imp_robot imp_config Eigen3::Eigen)
# imp_controller: the planner (canonical path → Σd), the controller (modes, safety, handoffs,
# telemetry) and the loop (stepped and real-time).
imp_library(imp_controller SOURCES planner.cpp controller.cpp loop.cpp task_config.cpp
            DEPS imp_control imp_geometry imp_paths imp_snapshot_codec imp_rt imp_bus imp_config)
