imp_test(mesh_model_test SOURCES mesh_model_test.cpp DEPS imp_geometry imp_test_fixtures)
imp_test(active_triangle_test SOURCES active_triangle_test.cpp DEPS imp_geometry imp_test_fixtures
         OPTIMIZED)
imp_test(surface_map_test SOURCES surface_map_test.cpp DEPS imp_geometry imp_test_fixtures)
imp_test(inverse_map_test SOURCES inverse_map_test.cpp DEPS imp_geometry imp_paths imp_test_fixtures)
if(TARGET imp_test_alloc_guard)
  imp_test(geometry_fixed_memory_test SOURCES geometry_fixed_memory_test.cpp
           DEPS imp_geometry imp_paths imp_test_fixtures imp_test_alloc_guard LABELS fixed_memory)
endif()
imp_benchmark(geometry_bench SOURCES geometry_bench.cpp DEPS imp_geometry imp_paths imp_test_fixtures)
