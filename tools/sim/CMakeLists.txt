# The simulator: scenario files, the MuJoCo world with the breathing balloon and its contact,
# the CPU RGB-D renderer, ground truth, actuator emulation behind the CAN codec, and the stepped
# simulation. MuJoCo stays a private dependency (its headers are only in world.cpp).
imp_library(imp_sim
  SOURCES scenario.cpp balloon.cpp renderer.cpp world.cpp ground_truth.cpp actuators.cpp
          simulation.cpp gravity_hold.cpp realtime.cpp truth.cpp
  DEPS imp_config imp_host_camera imp_bus imp_can_codec Eigen3::Eigen
  PRIVATE_DEPS imp_robot mujoco::mujoco Threads::Threads)
target_compile_definitions(imp_sim PRIVATE
  IMP_SIM_DEFAULT_URDF="${PROJECT_SOURCE_DIR}/target/robot/imp_arm5.urdf")
