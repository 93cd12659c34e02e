if(NOT IMP_WITH_DDS)
  return()
endif()
# DDS traffic over the loopback configuration: native only (Cyclone does not run under
# qemu-user), and never beside another DDS test (RESOURCE_LOCK: they would hear each other).
imp_test(dds_roundtrip_test SOURCES dds_roundtrip_test.cpp
         DEPS imp_shared_dds imp_test_link_samples LABELS integration native_only TIMEOUT 60
         RESOURCE_LOCK dds)
