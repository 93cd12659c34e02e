// From an experiment's result to what a user reads: the metrics of DESIGN.md §8, the text
// printed at the end of `imp dry-run` / `imp eval --scenario`, and the report folder.
#pragma once

#include <string>

#include "tools/dryrun/experiment.hpp"
#include "tools/eval/metrics.hpp"
#include "tools/eval/paper_tables.hpp"
#include "tools/report/json.hpp"
#include "tools/report/report.hpp"

namespace imp::dryrun {

struct EvaluatedRun {
  eval::RunMetrics metrics;
  std::size_t condition = report::kNoCondition;  ///< Table I column, if the run is one
  std::vector<eval::paper::GoalCheck> goals;     ///< DESIGN.md §9 goals this run can check
  std::string text;                              ///< the summary printed to the terminal
  report::Json json;                             ///< results.json
};

[[nodiscard]] EvaluatedRun evaluate(const sim::Scenario& scenario, const TaskSpec& task,
                                    const ExperimentOptions& options,
                                    const ExperimentResult& result);

/// The controller configuration file ([controller] table). @throws config::ConfigError
[[nodiscard]] control::ControllerConfig load_controller_config(const std::string& file);

/// Writes the report folder; returns what was written.
report::ReportFiles write_report(const std::string& dir, const std::string& title,
                                 const sim::Scenario& scenario, const ExperimentResult& result,
                                 const EvaluatedRun& run, bool plots);

}  // namespace imp::dryrun
