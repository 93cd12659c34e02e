# The `imp` executable: main.cpp plus every cmd_<name>.cpp in this folder. The libraries the
# commands use are linked when they exist (so the list may name stages not written yet).
file(GLOB IMP_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
imp_executable(imp SOURCES main.cpp cli_support.cpp dry_run_processes.cpp ${IMP_CLI_COMMANDS})
set(IMP_CLI_LIBS imp_config imp_sim imp_host_pipeline imp_dem imp_patch imp_surface imp_eval imp_dryrun
    imp_bench imp_host_publish imp_shared_auth imp_host_dds_camera)
foreach(lib ${IMP_CLI_LIBS})
  target_link_libraries(imp PRIVATE $<TARGET_NAME_IF_EXISTS:${lib}>)
endforeach()
# Every cmd_*.cpp registers itself with its own kHelp and kRegistrar: one TU each, never unified.
set_target_properties(imp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
                                     UNITY_BUILD OFF)
target_compile_definitions(imp PRIVATE IMP_CLI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(IMP_WITH_DDS)
  target_compile_definitions(imp PRIVATE IMP_HAVE_DDS=1)
else()
  target_compile_definitions(imp PRIVATE IMP_HAVE_DDS=0)
endif()
