# The imp command end to end with other processes.
if(IMP_WITH_DDS AND TARGET imp AND TARGET imp-target)
  # imp host --publish → imp-target over DDS (loopback configuration), a host killed and a new one
  # started: 26 s in real time.
  add_test(NAME host_to_target_dds_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/host_to_target_dds_test.sh $<TARGET_FILE:imp>
                   $<TARGET_FILE:imp-target> ${PROJECT_SOURCE_DIR})
  set_tests_properties(host_to_target_dds_test PROPERTIES LABELS "integration;native_only"
                       TIMEOUT 120 RESOURCE_LOCK dds)
endif()
