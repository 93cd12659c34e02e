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
           TIMEOUT 120)
  # Two network namespaces joined by veth (root only; skips otherwise).
  imp_test(netns_split_test NO_MAIN SOURCES netns_split_test.cpp
           DEPS imp_target_link imp_test_link_processes LABELS integration native_only
           TIMEOUT 90)
endif()

if(NOT IMP_TARGET_ONLY)
  # The link driving a real controller on the fake CAN bus (in-process DDS): native only.
  imp_test(controller_hooks_test SOURCES controller_hooks_test.cpp
           DEPS imp_target_link_controller imp_test_link_processes imp_test_fixtures
           LABELS integration native_only TIMEOUT 120)
  target_compile_definitions(controller_hooks_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
