# Tests of tools/report: the JSON value, the report folder and its plots.
imp_test(report_json_test SOURCES json_test.cpp DEPS imp_report)
imp_test(report_writer_test SOURCES report_test.cpp DEPS imp_report TIMEOUT 120)
