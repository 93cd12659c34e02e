imp_test(surface_test SOURCES surface_test.cpp DEPS imp_surface)
