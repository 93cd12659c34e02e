imp_test(unix_can_bus_test SOURCES unix_can_bus_test.cpp DEPS imp_bus TIMEOUT 60)
imp_test(socketcan_bus_test SOURCES socketcan_bus_test.cpp DEPS imp_bus TIMEOUT 60)
imp_test(joint_bus_test SOURCES joint_bus_test.cpp DEPS imp_bus TIMEOUT 60)
if(NOT IMP_SANITIZE AND NOT IMP_TSAN)
  imp_test(joint_bus_fixed_memory_test SOURCES joint_bus_fixed_memory_test.cpp
           DEPS imp_bus imp_test_alloc_guard LABELS fixed_memory TIMEOUT 60)
endif()
imp_benchmark(bus_bench SOURCES bus_bench.cpp DEPS imp_bus)
