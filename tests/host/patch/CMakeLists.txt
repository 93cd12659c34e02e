imp_test(surface_patch_test SOURCES surface_patch_test.cpp DEPS imp_patch imp_surface)
