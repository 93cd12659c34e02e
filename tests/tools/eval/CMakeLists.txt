# Tests of tools/eval: metrics on synthetic samples, the paper's tables and goal checks.
imp_test(eval_metrics_test SOURCES metrics_test.cpp DEPS imp_eval_metrics)
imp_test(eval_paper_tables_test SOURCES paper_tables_test.cpp DEPS imp_eval_metrics)
imp_test(eval_bench_runner_test SOURCES bench_runner_test.cpp DEPS imp_eval)
imp_test(eval_latency_test SOURCES latency_test.cpp DEPS imp_eval LABELS integration native_only
         TIMEOUT 60)
