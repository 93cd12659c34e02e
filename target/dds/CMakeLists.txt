# The target's DDS side. imp_link_validation: pure validation of every received sample (no DDS
# entities, unit tested and fuzzed). imp_target_link: the reader thread that takes samples,
# validates them and hands them to the controller's producer API, and the status writer.
if(NOT IMP_WITH_DDS)
  return()
endif()
imp_library(imp_link_validation SOURCES sample_validation.cpp
            DEPS imp_dds_msgs imp_shared_dds imp_shared_auth imp_snapshot_codec imp_geometry
                 imp_paths Eigen3::Eigen)
imp_library(imp_target_link SOURCES target_link.cpp
            DEPS imp_link_validation imp_shared_dds Threads::Threads)
imp_library(imp_target_link_controller SOURCES controller_hooks.cpp
            DEPS imp_target_link imp_controller)
