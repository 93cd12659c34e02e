# The imp command end to end with other processes.
if(IMP_WITH_DDS AND TARGET imp AND TARGET imp-target)
  # imp host --publish → imp-target over DDS, a host killed and a new one started; split across
  # two network namespaces with a link outage when run as root (30 s in real time), otherwise
  # over the loopback configuration (26 s).
  add_test(NAME host_to_target_dds_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/host_to_target_dds_test.sh $<TARGET_FILE:imp>
                   $<TARGET_FILE:imp-target> ${PROJECT_SOURCE_DIR})
  # Alone on the machine: it asserts mode transitions at real-time ages.
  set_tests_properties(host_to_target_dds_test PROPERTIES LABELS "integration;native_only"
                       TIMEOUT 120 RUN_SERIAL TRUE)
  # imp dry-run --processes: imp sim --publish-frames, imp host --source dds, imp-target; 30 s,
  # alone on the machine (its real-time figures are asserted).
  add_test(NAME dry_run_processes_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dry_run_processes_test.sh $<TARGET_FILE:imp>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(dry_run_processes_test PROPERTIES LABELS "integration;native_only"
                       TIMEOUT 180 RUN_SERIAL TRUE)
endif()

# The option reader of every imp subcommand (tools/imp/cli_support.cpp), in process.
imp_test(arg_reader_test SOURCES arg_reader_test.cpp ${PROJECT_SOURCE_DIR}/tools/imp/cli_support.cpp
         TIMEOUT 30)
target_compile_definitions(arg_reader_test PRIVATE IMP_CLI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
