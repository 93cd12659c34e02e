# Test support: the allocation and lock guard (not under sanitizers, which own malloc).
if(NOT IMP_SANITIZE AND NOT IMP_TSAN)
  add_library(imp_test_alloc_guard STATIC alloc_guard.cpp)
  target_include_directories(imp_test_alloc_guard PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(imp_test_alloc_guard PUBLIC ${CMAKE_DL_LIBS} Threads::Threads)
  imp_warnings(imp_test_alloc_guard)
  imp_test(alloc_guard_test SOURCES alloc_guard_test.cpp DEPS imp_test_alloc_guard
           LABELS fixed_memory)
endif()

# Test meshes for the canonical-space geometry (used by shared/, target/ and benchmarks).
add_library(imp_test_fixtures STATIC patch_fixtures.cpp)
target_include_directories(imp_test_fixtures PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imp_test_fixtures PUBLIC imp_geometry GTest::gtest)
imp_warnings(imp_test_fixtures)
