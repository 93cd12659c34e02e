# Tests of tools/report: the JSON value, the report folder, and (integration: python3 and
# matplotlib take tens of seconds on a busy machine) the PNG plots.
imp_test(report_json_test SOURCES json_test.cpp DEPS imp_report)
imp_test(report_writer_test SOURCES report_test.cpp DEPS imp_report
         ARGS --gtest_filter=-Report.MakesThePlotsWithMatplotlib)
imp_test(report_plots_test EXECUTABLE report_writer_test LABELS integration TIMEOUT 180
         ARGS --gtest_filter=Report.MakesThePlotsWithMatplotlib)

# tools/report/wakeup_trace.py (the kernel-trace split of a loop's wake-up latency) on a
# synthetic trace whose delays are known; Python's standard library only.
find_program(IMP_PYTHON3 python3)
if(IMP_PYTHON3)
  add_test(NAME wakeup_trace_test
           COMMAND ${IMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/wakeup_trace_test.py)
  set_tests_properties(wakeup_trace_test PROPERTIES LABELS script TIMEOUT 60
                       ENVIRONMENT "IMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
