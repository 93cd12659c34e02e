imp_test(dem_test SOURCES dem_test.cpp DEPS imp_dem imp_surface)
imp_benchmark(dem_bench SOURCES dem_bench.cpp DEPS imp_dem imp_surface)
if(TARGET imp)
  add_test(NAME imp_param_cli_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/imp_param_cli_test.sh $<TARGET_FILE:imp>)
  set_tests_properties(imp_param_cli_test PROPERTIES LABELS integration TIMEOUT 60)
endif()
