imp_test(paths_test SOURCES paths_test.cpp DEPS imp_paths LABELS unit)
if(TARGET imp_test_alloc_guard)
  imp_test(paths_fixed_memory_test SOURCES paths_fixed_memory_test.cpp
           DEPS imp_paths imp_test_alloc_guard LABELS fixed_memory)
endif()
