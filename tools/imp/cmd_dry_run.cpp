// `imp dry-run`: the default simulated experiment (or any scenario) in one process on a virtual
// clock — simulator, full host pipeline, target controller over the CAN frame codec — then the
// Table I metrics beside the paper's and a report folder.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "host/pipeline/pipeline_config.hpp"
#include "tools/dryrun/experiment.hpp"
#include "tools/dryrun/run_report.hpp"
#include "tools/dryrun/task_spec.hpp"
#include "tools/imp/command.hpp"
#include "tools/imp/dry_run_processes.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::cli {
namespace {

constexpr const char* kHelp =
    "usage: imp dry-run [options]\n"
    "\n"
    "Runs one simulated experiment on one PC, in one process on a virtual clock: the simulated\n"
    "arm, balloon and RGB-D camera (imp sim), the full host pipeline on every camera frame\n"
    "(segmentation, point cloud, FEM tracking, DEM, snapshot) and the target's 200 Hz\n"
    "controller driving the simulated actuators through MIT CAN frames on a Unix socket pair.\n"
    "Prints the run's Table I metrics beside the paper's and writes a report folder\n"
    "(summary.md, samples.csv, frames.csv, results.json, run.json, paths/errors/occlusion PNGs).\n"
    "Deterministic: the same files give the same numbers.\n"
    "\n"
    "options:\n"
    "  --scenario FILE    world and run (default tools/scenarios/default.toml: balloon\n"
    "                     breathing at 0.5 Hz, 20 s; reference: docs/scenarios.md)\n"
    "  --task FILE        task TOML, table [task] (default: circle of 2.5 cm in the DCS at\n"
    "                     +3 cm, one lap per 10 s; reference: docs/dry-run.md)\n"
    "  --pipeline FILE    host pipeline TOML (default tools/dryrun/pipeline.toml; docs/host.md)\n"
    "  --controller FILE  controller TOML, table [controller] (default: built-in;\n"
    "                     docs/configuration.md)\n"
    "  --out DIR          report folder (default: dry-run-report)\n"
    "  --seconds N        simulated seconds (default: the scenario's run.duration_s)\n"
    "  --latency S        modelled camera-capture -> snapshot-in-use latency (default 0.040)\n"
    "  --log              also write the simulator's ground-truth log to DIR/ground-truth\n"
    "  --snapshots FILE   also write the host's topology and every snapshot it made to FILE\n"
    "                     (the format of imp host --out: docs/host.md)\n"
    "  --no-baselines     skip the DVP/DVPO baselines (faster)\n"
    "  --no-plots         do not make the PNG plots\n"
    "  --json             print run.json (metrics, counters, timings) instead of the summary\n"
    "  --processes        the same run as three processes on this PC, in real time, over\n"
    "                     loopback DDS: imp sim --publish-frames (world, camera, actuators on\n"
    "                     a CAN Unix socket), imp host --source dds --publish, imp-target\n"
    "                     (its telemetry to DIR/telemetry.csv); then the IMP and Robot errors\n"
    "                     from the telemetry against the scenario's true R(t). Circle tasks\n"
    "                     in the DCS; no baselines. Writes DIR/summary.md, results.json and\n"
    "                     each process's output (sim.out, host.out, target.out)\n"
    "  --imp-target PATH  with --processes: the controller binary (default: the build tree's)\n"
    "  --host-netns NS    with --processes: run imp host in the network namespace NS (ip netns\n"
    "                     exec; root), imp sim and imp-target in this one: a PC-board split\n"
    "                     over whatever link joins them (tests/tools/imp: a veth pair)\n"
    "  --host-dds FILE    with --processes: imp host's Cyclone configuration (default: this\n"
    "                     process's CYCLONEDDS_URI, else the loopback-only file)\n"
    "  --quiet            no progress line\n"
    "  -h, --help         this text\n";

int run_dry_run(int argc, char** argv) {
  std::string scenario_file = source_file("tools/scenarios/default.toml");
  std::string pipeline_file = source_file("tools/dryrun/pipeline.toml");
  std::string task_file, controller_file, out_dir = "dry-run-report";
  dryrun::ExperimentOptions options;
  bool json = false, quiet = false, plots = true, log = false, processes = false;
  std::string imp_target, host_netns, host_dds;
  ArgReader args(argc, argv, "imp dry-run");
  while (args.next()) {
    if (args.help()) {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (args.is("--scenario")) {
      scenario_file = args.value();
    } else if (args.is("--task")) {
      task_file = args.value();
    } else if (args.is("--pipeline")) {
      pipeline_file = args.value();
    } else if (args.is("--controller")) {
      controller_file = args.value();
    } else if (args.is("--out")) {
      out_dir = args.value();
    } else if (args.is("--seconds")) {
      options.duration_s = args.number(0.0, 3600.0);
    } else if (args.is("--latency")) {
      options.host_latency_s = args.number(0.0, 1.0);
    } else if (args.flag("--log")) {
      log = true;
    } else if (args.is("--snapshots")) {
      options.snapshot_file = args.value();
    } else if (args.flag("--no-baselines")) {
      options.baselines = false;
    } else if (args.flag("--no-plots")) {
      plots = false;
    } else if (args.flag("--json")) {
      json = true;
    } else if (args.flag("--processes")) {
      processes = true;
    } else if (args.is("--imp-target")) {
      imp_target = args.value();
    } else if (args.is("--host-netns")) {
      host_netns = args.value();
    } else if (args.is("--host-dds")) {
      host_dds = args.value();
    } else if (args.flag("--quiet")) {
      quiet = true;
    } else {
      args.unknown();
    }
  }
  if (processes) {
    ProcessesRun pr;
    pr.scenario_file = scenario_file;
    pr.pipeline_file = pipeline_file;
    pr.task = task_file.empty() ? dryrun::TaskSpec{} : dryrun::load_task_spec(task_file);
    pr.out_dir = out_dir;
    pr.seconds = options.duration_s;
    pr.imp_target = imp_target;
    pr.host_netns = host_netns;
    pr.host_dds_file = host_dds;
    pr.quiet = quiet;
    pr.json = json;
    if (!controller_file.empty() || log || !options.baselines || options.host_latency_s != 0.040 ||
        !options.snapshot_file.empty()) {
      throw std::invalid_argument(
          "--processes: --controller, --log, --snapshots, --no-baselines and --latency apply to "
          "the in-process run only (the processes measure their latency; no baselines)");
    }
    return run_dry_run_processes(pr);
  }
  if (!host_netns.empty() || !host_dds.empty()) {
    throw std::invalid_argument("--host-netns and --host-dds apply to --processes only");
  }

  const sim::Scenario scenario = sim::load_scenario(scenario_file);
  const dryrun::TaskSpec task =
      task_file.empty() ? dryrun::TaskSpec{} : dryrun::load_task_spec(task_file);
  const host::PipelineConfig pipeline =
      pipeline_file.empty() ? host::PipelineConfig{} : host::load_pipeline_config(pipeline_file);
  const control::ControllerConfig controller = controller_file.empty()
                                                   ? control::ControllerConfig{}
                                                   : dryrun::load_controller_config(controller_file);
  if (log) options.log_dir = out_dir + "/ground-truth";
  const bool tty = !quiet;
  if (tty) {
    options.progress = [](double t, double total) {
      std::fprintf(stderr, "\rimp dry-run: %5.1f / %.1f s simulated", t, total);
      std::fflush(stderr);
    };
    std::fprintf(stderr, "imp dry-run: scenario '%s' (%s)\n", scenario.name.c_str(),
                 scenario_file.c_str());
  }
  const dryrun::ExperimentResult result =
      dryrun::run_experiment(scenario, task, pipeline, controller, options);
  if (tty) std::fputs("\n", stderr);
  const dryrun::EvaluatedRun run = dryrun::evaluate(scenario, task, options, result);
  const report::ReportFiles files =
      dryrun::write_report(out_dir, "Dry run — " + scenario.name, scenario, result, run, plots);
  {
    // results.json (written by the report) holds the metrics; run.json adds the host's and the
    // target's counters and timings of this run (docs/dry-run.md).
    std::ofstream f(out_dir + "/run.json");
    f << run.json.dump(2) << '\n';
    if (!f) throw std::runtime_error(out_dir + "/run.json: cannot write");
  }
  if (json) {
    std::fputs((run.json.dump(2) + "\n").c_str(), stdout);
  } else {
    std::fputs(run.text.c_str(), stdout);
    std::printf("\nreport: %s/summary.md%s\n", out_dir.c_str(),
                files.plots_made ? " (with plots)" : (" (no plots: " + files.plot_message + ")").c_str());
  }
  return 0;
}

const Registrar kRegistrar{{"dry-run", "one simulated experiment end to end, with its metrics",
                            run_dry_run}};

}  // namespace
}  // namespace imp::cli
