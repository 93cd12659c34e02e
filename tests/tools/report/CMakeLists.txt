# Tests of tools/report: the JSON value, the report folder, and (integration: python3 and
# matplotlib take tens of seconds on a busy machine) the PNG plots.
imp_test(report_json_test SOURCES json_test.cpp DEPS imp_report)
imp_test(report_writer_test SOURCES report_test.cpp DEPS imp_report
         ARGS --gtest_filter=-Report.MakesThePlotsWithMatplotlib)
imp_test(report_plots_test EXECUTABLE report_writer_test LABELS integration TIMEOUT 180
         ARGS --gtest_filter=Report.MakesThePlotsWithMatplotlib)
