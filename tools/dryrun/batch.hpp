// Many experiments on worker threads (`imp eval paper`: 22 runs, two at a time on two cores).
//
// Each job is one run_experiment() call on its own simulator, pipeline and controller; they
// share only read-only configuration, so runs are independent and each one's result is the
// same as when run alone (every run is deterministic on its virtual clock). A job may add
// follow-up jobs when it finishes (a recorded demonstration, then its replays).
//
// Configuration time only: allocates, locks, throws.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "host/pipeline/pipeline_config.hpp"
#include "target/control/controller.hpp"
#include "tools/dryrun/experiment.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::dryrun {

struct BatchJob {
  std::string label;  ///< for the progress line
  sim::Scenario scenario;
  control::Task task;
  bool baselines = false;
  double seconds = 20.0;
  std::shared_ptr<const Demonstration> demonstration;  ///< null: none
  /// Called when the run has finished, on its worker thread, one call at a time: take the
  /// result and return follow-up jobs (or none).
  std::function<std::vector<BatchJob>(ExperimentResult&&)> done;
};

struct BatchOptions {
  int workers = 1;
  int expected_jobs = 0;  ///< for the progress line ("run 3/22"), including follow-ups
  bool progress = true;   ///< one progress line on stderr, rewritten in place
};

/// Runs the jobs and their follow-ups to the end; the first exception a run throws is
/// rethrown here once the running jobs have finished (no new ones start after it).
void run_batch(std::vector<BatchJob> jobs, const host::PipelineConfig& pipeline,
               const control::ControllerConfig& controller, const BatchOptions& options);

/// The default number of workers: the online CPUs, at most 4.
[[nodiscard]] int default_batch_workers();

}  // namespace imp::dryrun
