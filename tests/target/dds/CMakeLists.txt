if(NOT IMP_WITH_DDS)
  return()
endif()
add_library(imp_test_link_samples STATIC link_samples.cpp)
target_link_libraries(imp_test_link_samples PUBLIC imp_test_fixtures imp_shared_dds
                      imp_snapshot_codec GTest::gtest)
imp_warnings(imp_test_link_samples)

# Pure validation: no DDS traffic, so it also runs under ASan and under qemu-aarch64.
imp_test(sample_validation_test SOURCES sample_validation_test.cpp
         DEPS imp_link_validation imp_test_link_samples LABELS unit TIMEOUT 60)

if(NOT IMP_TARGET_ONLY)
  add_library(imp_test_link_processes STATIC link_processes.cpp)
  target_link_libraries(imp_test_link_processes PUBLIC imp_host_publish imp_test_link_samples)
  imp_warnings(imp_test_link_processes)
  # DDS traffic (a host child process over the loopback configuration): native only.
  imp_test(target_link_test NO_MAIN SOURCES target_link_test.cpp
           DEPS imp_target_link imp_test_link_processes LABELS integration native_only
           TIMEOUT 120 RESOURCE_LOCK dds)
  # Host and target split across two network namespaces: tests/tools/imp/host_to_target_dds_test.sh
  # runs the real imp host and imp-target that way.
endif()

if(NOT IMP_TARGET_ONLY)
  # The link driving a real controller on the fake CAN bus (in-process DDS): native only.
  imp_test(controller_hooks_test SOURCES controller_hooks_test.cpp
           DEPS imp_target_link_controller imp_test_link_processes imp_test_fixtures
           LABELS integration native_only TIMEOUT 120 RESOURCE_LOCK dds)
  target_compile_definitions(controller_hooks_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# libFuzzer (clang, -DIMP_FUZZ=ON): the sample validators, run as a bounded ctest (label fuzz)
# from the seed corpus in fuzz_corpus/ (10^5 executions; fails on a crash or sanitizer report).
imp_fuzz(sample_validation_fuzz SOURCES sample_validation_fuzz.cpp
         DEPS imp_link_validation imp_test_link_samples
         CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus
         INSTRUMENT imp_link_validation imp_shared_dds imp_shared_auth imp_geometry
                    imp_snapshot_codec imp_paths)
