# Evaluation against the paper (DESIGN.md §8–9): the metrics and the paper's tables (pure, no
# I/O) in imp_eval_metrics; imp_eval adds the benchmark runner and the latency measurement and
# brings the baselines and the report writer with it, so `imp` links one library.
imp_library(imp_eval_metrics SOURCES metrics.cpp paper_tables.cpp DEPS Eigen3::Eigen)
imp_library(imp_eval SOURCES process.cpp bench_runner.cpp latency.cpp
            DEPS imp_eval_metrics imp_report imp_baselines Threads::Threads)
