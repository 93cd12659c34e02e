imp_test(surface_test SOURCES surface_test.cpp DEPS imp_surface)
imp_test(fitted_normals_test SOURCES fitted_normals_test.cpp DEPS imp_surface)
