# Tests of target/app: the file formats and demo balloon (unit) and imp-target as a process
# (integration: it runs the real-time loop for a few seconds).
imp_test(patch_files_test SOURCES patch_files_test.cpp DEPS imp_target_app TIMEOUT 60)
imp_test(imp_target_test SOURCES imp_target_test.cpp LABELS integration TIMEOUT 120)
add_dependencies(imp_target_test imp-target)
target_compile_definitions(imp_target_test PRIVATE IMP_TARGET_EXE="$<TARGET_FILE:imp-target>")
