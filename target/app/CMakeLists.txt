# imp-target: the controller as a program (configuration, bus, snapshot player or DDS link,
# real-time loop).
imp_library(imp_target_app SOURCES patch_files.cpp target_config.cpp loopback_actuators.cpp
            DEPS imp_controller imp_snapshot_codec imp_bus imp_config)
imp_executable(imp-target SOURCES main.cpp DEPS imp_target_app)
target_compile_definitions(imp-target PRIVATE
                           IMP_DEFAULT_URDF="${PROJECT_SOURCE_DIR}/target/robot/imp_arm5.urdf")
if(IMP_WITH_DDS)
  imp_library(imp_target_dds_input SOURCES dds_input.cpp
              DEPS imp_target_app imp_target_link_controller imp_shared_auth)
  target_compile_definitions(imp_target_dds_input PRIVATE
      IMP_DEFAULT_DDS_CONFIG="${PROJECT_SOURCE_DIR}/protocol/dds/cyclonedds-loopback.xml")
  target_link_libraries(imp-target PRIVATE imp_target_dds_input)
  target_compile_definitions(imp-target PRIVATE IMP_HAVE_DDS=1)
else()
  target_compile_definitions(imp-target PRIVATE IMP_HAVE_DDS=0)
endif()
