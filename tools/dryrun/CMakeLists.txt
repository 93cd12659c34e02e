# The in-process dry run: simulator + host pipeline + target controller on one virtual clock.
imp_library(imp_dryrun SOURCES task_spec.cpp experiment.cpp run_report.cpp batch.cpp
            DEPS imp_sim imp_host_pipeline imp_controller imp_robot imp_bus imp_baselines
                 imp_eval_metrics imp_report imp_paths imp_config Threads::Threads)
