# The host's DDS writers (topology, snapshots, task) and the status reader.
if(NOT IMP_WITH_DDS)
  return()
endif()
imp_library(imp_host_publish SOURCES host_publisher.cpp
            DEPS imp_shared_dds imp_shared_auth imp_dds_msgs imp_geometry imp_paths Eigen3::Eigen)
