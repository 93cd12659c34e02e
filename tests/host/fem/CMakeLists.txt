imp_test(corotational_model_test SOURCES corotational_model_test.cpp DEPS imp_fem)
target_compile_definitions(corotational_model_test PRIVATE
  IMP_MESH_FIXTURES="${PROJECT_SOURCE_DIR}/tests/host/mesh/fixtures")
imp_test(lame_sphere_test SOURCES lame_sphere_test.cpp DEPS imp_fem)
imp_test(pcg_solver_test SOURCES pcg_solver_test.cpp DEPS imp_fem)
