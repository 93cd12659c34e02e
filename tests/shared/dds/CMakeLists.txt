if(NOT IMP_WITH_DDS)
  return()
endif()
# DDS traffic over the loopback configuration: native only (Cyclone does not run under qemu-user).
imp_test(dds_roundtrip_test SOURCES dds_roundtrip_test.cpp
         DEPS imp_shared_dds imp_test_link_samples LABELS integration native_only TIMEOUT 60)
