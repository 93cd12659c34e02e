# Tests of tools/sim: scenario files, the balloon and its contact, the renderer against analytic
# geometry, the MuJoCo world, actuator emulation over the Unix-socket CAN backend, the stepped
# simulation and its ground-truth log; the speed benchmark.
imp_test(sim_scenario_test SOURCES scenario_test.cpp DEPS imp_sim TIMEOUT 60)
target_compile_definitions(sim_scenario_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imp_test(sim_balloon_test SOURCES balloon_test.cpp DEPS imp_sim TIMEOUT 60)
imp_test(sim_renderer_test SOURCES renderer_test.cpp DEPS imp_sim TIMEOUT 120 OPTIMIZED)
# MuJoCo in the loop: native only, as the robot model's MuJoCo cross-check.
imp_test(sim_world_test SOURCES world_test.cpp DEPS imp_sim imp_robot LABELS unit native_only
         TIMEOUT 120)
imp_test(sim_actuators_test SOURCES actuators_test.cpp DEPS imp_sim imp_bus
         LABELS unit native_only TIMEOUT 60)
imp_test(sim_simulation_test SOURCES simulation_test.cpp DEPS imp_sim LABELS unit native_only
         TIMEOUT 120)
imp_benchmark(sim_bench SOURCES sim_bench.cpp DEPS imp_sim)
# `imp sim` as a separate real-time process driven over its Unix socket by the target's JointBus.
imp_test(sim_realtime_process_test SOURCES realtime_process_test.cpp DEPS imp_sim imp_bus
         LABELS integration native_only TIMEOUT 60)
add_dependencies(sim_realtime_process_test imp)
target_compile_definitions(sim_realtime_process_test PRIVATE IMP_BINARY="$<TARGET_FILE:imp>"
                           IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The target's controller ticking on the simulation's clock over the socketpair.
imp_test(sim_controller_loop_test SOURCES controller_loop_test.cpp
         DEPS imp_sim imp_controller imp_robot imp_bus LABELS unit native_only TIMEOUT 60)
