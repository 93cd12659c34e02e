imp_test(tet_mesh_test SOURCES tet_mesh_test.cpp DEPS imp_tetmesh)
imp_test(hemisphere_mesher_test SOURCES hemisphere_mesher_test.cpp DEPS imp_tetmesh)
imp_test(surface_extraction_test SOURCES surface_extraction_test.cpp DEPS imp_tetmesh)
imp_test(mesh_files_test SOURCES mesh_files_test.cpp DEPS imp_tetmesh)
target_compile_definitions(mesh_files_test PRIVATE
  IMP_MESH_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
imp_test(object_mesh_test SOURCES object_mesh_test.cpp DEPS imp_tetmesh)
