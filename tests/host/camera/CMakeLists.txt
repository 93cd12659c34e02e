imp_test(recording_test SOURCES recording_test.cpp DEPS imp_host_camera TIMEOUT 60)
