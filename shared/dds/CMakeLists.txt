# Thin C++ RAII over the Cyclone DDS C API, the QoS of every imp topic, copies between the C++
# models and the generated samples, and the HMAC signing of the messages (host and target).
if(NOT IMP_WITH_DDS)
  return()
endif()
imp_library(imp_shared_dds SOURCES entity.cpp qos.cpp convert.cpp signing.cpp
            DEPS CycloneDDS::ddsc imp_dds_msgs imp_shared_auth imp_geometry Eigen3::Eigen)
target_compile_definitions(imp_shared_dds PRIVATE IMP_SOURCE_DIR_STRING="${PROJECT_SOURCE_DIR}")
