# Report folders of evaluated runs: Markdown summary, CSV logs, results.json, PNG plots made by
# the python3/matplotlib scripts beside this file.
imp_library(imp_report SOURCES json.cpp report.cpp DEPS imp_eval_metrics)
target_compile_definitions(imp_report PRIVATE IMP_REPORT_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
