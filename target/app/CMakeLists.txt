# imp-target: the controller as a program (configuration, bus, snapshot player, real-time loop).
imp_library(imp_target_app SOURCES patch_files.cpp target_config.cpp loopback_actuators.cpp
            DEPS imp_controller imp_snapshot_codec imp_bus imp_config)
imp_executable(imp-target SOURCES main.cpp DEPS imp_target_app)
target_compile_definitions(imp-target PRIVATE
                           IMP_DEFAULT_URDF="${PROJECT_SOURCE_DIR}/target/robot/imp_arm5.urdf")
