# Tests of target/control: the stiffness law, the planner, the controller (modes, safety,
# handoffs), their fixed-memory proofs and the benchmarks.
# The two simulated free motions (energy over many integration steps) are their own test, label
# accuracy: the sanitizer phase of tools/test leaves them out (20 s of its time, the law's code
# runs in every other case there too).
set(_law_accuracy "StiffnessLaw.DampedFreeMotionNeverGainsEnergy:StiffnessLaw.UndampedFreeMotionConservesEnergyOnlyWithTheCouplingMoment")
imp_test(stiffness_law_test SOURCES stiffness_law_test.cpp DEPS imp_control
         ARGS --gtest_filter=-${_law_accuracy})
imp_test(stiffness_law_accuracy_test EXECUTABLE stiffness_law_test LABELS unit accuracy
         ARGS --gtest_filter=${_law_accuracy})
target_compile_definitions(stiffness_law_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imp_test(joint_friction_test SOURCES joint_friction_test.cpp DEPS imp_control)
target_compile_definitions(joint_friction_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imp_test(planner_test SOURCES planner_test.cpp DEPS imp_controller imp_test_fixtures TIMEOUT 60)
imp_test(controller_handoff_test SOURCES controller_handoff_test.cpp
         DEPS imp_controller imp_test_fixtures LABELS tsan TIMEOUT 300)
target_compile_definitions(controller_handoff_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imp_test(task_config_test SOURCES task_config_test.cpp DEPS imp_controller TIMEOUT 60)
imp_test(controller_test SOURCES controller_test.cpp DEPS imp_controller imp_test_fixtures
         TIMEOUT 120)
target_compile_definitions(controller_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(NOT IMP_SANITIZE AND NOT IMP_TSAN)
  imp_test(stiffness_fixed_memory_test SOURCES stiffness_fixed_memory_test.cpp
           DEPS imp_control imp_test_alloc_guard LABELS fixed_memory)
  target_compile_definitions(stiffness_fixed_memory_test
                             PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  imp_test(controller_fixed_memory_test SOURCES controller_fixed_memory_test.cpp
           DEPS imp_controller imp_test_fixtures imp_test_alloc_guard LABELS fixed_memory
           TIMEOUT 120)
  target_compile_definitions(controller_fixed_memory_test
                             PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

imp_benchmark(target_control_bench SOURCES target_control_bench.cpp DEPS imp_control)
if(TARGET target_control_bench)
  target_compile_definitions(target_control_bench PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

imp_benchmark(controller_bench SOURCES controller_bench.cpp
              DEPS imp_controller imp_test_fixtures)
if(TARGET controller_bench)
  target_compile_definitions(controller_bench PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# libFuzzer (IMP_FUZZ, clang): the task parser on arbitrary TOML text.
imp_fuzz(task_config_fuzz SOURCES task_config_fuzz.cpp DEPS imp_controller
         CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus
         INSTRUMENT imp_controller imp_control imp_config imp_paths)
