# Evaluation against the paper (DESIGN.md §8–9): the metrics and the paper's tables (pure, no
# I/O) in imp_eval_metrics; imp_eval adds the benchmark runner and the latency measurement (the
# target's RealtimeLoop with emulated actuators, hence imp_controller and imp_sim) and brings the
# baselines and the report writer with it, so `imp` links one library.
imp_library(imp_eval_metrics SOURCES metrics.cpp paper_tables.cpp DEPS Eigen3::Eigen)
imp_library(imp_eval SOURCES process.cpp bench_runner.cpp latency.cpp target_loop_latency.cpp
            DEPS imp_eval_metrics imp_report imp_baselines imp_controller imp_robot imp_bus imp_sim
                 imp_rt Threads::Threads)
target_compile_definitions(imp_eval PRIVATE
  IMP_EVAL_DEFAULT_URDF="${PROJECT_SOURCE_DIR}/target/robot/imp_arm5.urdf")
