# Tests of tools/baselines: DVP / DVPO on synthetic spheres.
imp_test(direct_visual_planner_test SOURCES direct_visual_planner_test.cpp
         DEPS imp_baselines imp_eval_metrics)
