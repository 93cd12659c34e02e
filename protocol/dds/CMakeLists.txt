# DDS message types generated from imp_msgs.idl by Cyclone DDS's idlc (package cyclonedds-tools,
# CMake function idlc_generate() from the CycloneDDS package), compiled once into imp_dds_msgs.
# The Cyclone configurations (*.xml) live next to it.
if(NOT IMP_WITH_DDS)
  return()
endif()

idlc_generate(TARGET imp_dds_msgs_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/imp_msgs.idl
              DEFAULT_EXTENSIBILITY final WARNINGS no-implicit-extensibility)
add_library(imp_dds_msgs STATIC ${CMAKE_CURRENT_BINARY_DIR}/imp_msgs.c)
add_dependencies(imp_dds_msgs imp_dds_msgs_idl_generate)
target_include_directories(imp_dds_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(imp_dds_msgs PUBLIC CycloneDDS::ddsc imp_protocol)
