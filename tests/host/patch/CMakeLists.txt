imp_test(surface_patch_test SOURCES surface_patch_test.cpp DEPS imp_patch imp_surface OPTIMIZED)
if(TARGET imp_test_alloc_guard)
  imp_test(patch_fixed_memory_test SOURCES patch_fixed_memory_test.cpp
           DEPS imp_patch imp_snapshot_builder imp_surface imp_test_alloc_guard LABELS fixed_memory)
endif()
