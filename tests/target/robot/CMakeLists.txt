# Tests of target/robot: parsing, kinematics, gravity and IK; MuJoCo cross-check (native only).
imp_test(robot_model_test SOURCES robot_model_test.cpp DEPS imp_robot)
target_compile_definitions(robot_model_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(NOT IMP_TARGET_ONLY)
  imp_test(robot_model_mujoco_test SOURCES robot_model_mujoco_test.cpp
           DEPS imp_robot mujoco::mujoco LABELS unit native_only)
  target_compile_definitions(robot_model_mujoco_test
                             PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
