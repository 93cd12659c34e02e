# Tests of tools/dryrun: short evaluation runs of the whole loop (simulator, host pipeline,
# controller) checked against loose bounds, so a regression in any stage fails; the TEACH
# demonstration and its replay; the batch runner.
imp_test(experiment_test SOURCES experiment_test.cpp DEPS imp_dryrun imp_eval_metrics
         LABELS integration native_only TIMEOUT 300 COST 35)
target_compile_definitions(experiment_test PRIVATE IMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
