imp_test(dem_test SOURCES dem_test.cpp DEPS imp_dem imp_surface)
imp_benchmark(dem_bench SOURCES dem_bench.cpp DEPS imp_dem imp_surface)
