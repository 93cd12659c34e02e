imp_test(fem_tracker_test SOURCES fem_tracker_test.cpp synthetic_balloon.cpp
  DEPS imp_fem_tracker LABELS unit TIMEOUT 120 COST 60)
imp_benchmark(fem_tracker_bench SOURCES fem_tracker_bench.cpp synthetic_balloon.cpp
  DEPS imp_fem_tracker)
imp_test(depth_render_test SOURCES depth_render_test.cpp DEPS imp_fem_tracker LABELS unit)
if(NOT IMP_SANITIZE AND NOT IMP_TSAN)
  imp_test(fem_tracker_fixed_memory_test
    SOURCES fem_tracker_fixed_memory_test.cpp synthetic_balloon.cpp
    DEPS imp_fem_tracker imp_test_alloc_guard LABELS fixed_memory)
endif()
