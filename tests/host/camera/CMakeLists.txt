imp_test(recording_test SOURCES recording_test.cpp DEPS imp_host_camera TIMEOUT 60)
# The camera over DDS: sample conversion and validation (no network), and one frame through the
# loopback configuration.
if(IMP_WITH_DDS)
  imp_test(dds_camera_test SOURCES dds_camera_test.cpp DEPS imp_host_dds_camera
           LABELS unit native_only RESOURCE_LOCK dds TIMEOUT 60)
endif()
