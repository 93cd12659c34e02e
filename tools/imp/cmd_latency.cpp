// `imp latency`: wake-up latency of a 200 Hz SCHED_FIFO loop beside cyclictest at the same
// period and priority in the same run (docs/latency.md).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "tools/eval/latency.hpp"
#include "tools/imp/command.hpp"
#include "tools/imp/dry_run_processes.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::cli {
namespace {

constexpr const char* kHelp =
    "usage: imp latency --seconds N [--priority P] [options]\n"
    "\n"
    "Runs, at the same time and for N seconds, the target's 200 Hz real-time loop\n"
    "(target/control RealtimeLoop: SCHED_FIFO, absolute-time clock_nanosleep, mlockall,\n"
    "prefaulted stack, around a real Controller::tick() with emulated actuators on an\n"
    "in-process CAN bus) and cyclictest (rt-tests) at the same period and priority, both\n"
    "on the same CPU (--cpu); prints wake-up latency p50/p99/p99.9/max of both over\n"
    "cyclictest's run, their ratio and the tick's compute time.\n"
    "Needs SCHED_FIFO: refuses with a how-to when it cannot have it.\n"
    "\n"
    "options:\n"
    "  --seconds N        run length, 1..3600 (required)\n"
    "  --priority P       SCHED_FIFO priority of both, 1..99 (default 80)\n"
    "  --period-us U      period (default 5000 = 200 Hz)\n"
    "  --loop KIND        target (default): the controller's RealtimeLoop in this process;\n"
    "                     reference: a loop of the same discipline with a stand-in compute;\n"
    "                     processes: imp-target as its own process in real-time mode in the\n"
    "                     three-process run (imp sim publishing camera frames over DDS and\n"
    "                     running the actuators, imp host --source dds --publish), measured\n"
    "                     from its telemetry, with the end-to-end capture → use latency;\n"
    "                     sim: imp-target as its own process with imp sim alone in another\n"
    "                     (its actuators on the CAN socket; no host, so no patch: the\n"
    "                     controller waits for one, as the target loop does)\n"
    "  --scenario FILE    processes, sim: the simulator's scenario (default\n"
    "                     tools/scenarios/default.toml)\n"
    "  --pipeline FILE    processes: the host pipeline (default tools/dryrun/pipeline.toml)\n"
    "  --imp-target PATH  processes, sim: the controller binary (default: the build tree's)\n"
    "  --work-us W        reference loop: stand-in compute per tick (default 20)\n"
    "  --urdf FILE        target loop: the arm model (default: target/robot/imp_arm5.urdf)\n"
    "  --cpu C            pin both to CPU C, so that they share the same CPU's load, as a\n"
    "                     board's control thread has its own core (default: the last CPU;\n"
    "                     -1: neither pinned, each where the scheduler puts it)\n"
    "  --phase-us U       the loop's ticks U µs after cyclictest's, both aligned to\n"
    "                     CLOCK_MONOTONIC (cyclictest --secaligned; [realtime] phase_us),\n"
    "                     so that on one CPU at one priority neither waits for the other.\n"
    "                     Default: half the period; with processes and sim, the largest\n"
    "                     multiple of gcd(period, camera frame period) not above it (1667\n"
    "                     at 200 Hz beside 30 Hz), so that both meet every phase of the\n"
    "                     camera's frame cycle equally often. -1: neither aligned, their\n"
    "                     distance left to chance\n"
    "  --cyclictest PATH  the cyclictest binary (default: cyclictest in PATH)\n"
    "  --out DIR          write latency_histogram.csv/.png, the cyclictest histogram and\n"
    "                     results.json (keys: docs/latency.md) to DIR\n"
    "  --json             print results.json instead of the table\n"
    "  -h, --help         this text\n";

int run_latency(int argc, char** argv) {
  eval::LatencyOptions o;
  ProcessLoopFiles files;
  bool json = false;
  bool have_seconds = false;
  bool have_cpu = false;
  bool have_phase = false;
  ArgReader args(argc, argv, "imp latency");
  while (args.next()) {
    if (args.help()) {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (args.is("--seconds")) {
      o.seconds = args.number(0.0, 1e9);
      have_seconds = true;
    } else if (args.is("--priority")) {
      o.priority = static_cast<int>(args.integer(0, 1000000000));
    } else if (args.is("--period-us")) {
      o.period_us = args.integer(0, 1000000000);
    } else if (args.is("--loop")) {
      const std::string kind = args.value();
      if (kind == "target") {
        o.loop = eval::LoopKind::kTarget;
      } else if (kind == "reference") {
        o.loop = eval::LoopKind::kReference;
      } else if (kind == "processes") {
        o.loop = eval::LoopKind::kProcesses;
      } else if (kind == "sim") {
        o.loop = eval::LoopKind::kSim;
      } else {
        args.fail("--loop: '" + kind + "' is not target, reference, processes or sim");
      }
    } else if (args.is("--scenario")) {
      files.scenario_file = args.value();
    } else if (args.is("--pipeline")) {
      files.pipeline_file = args.value();
    } else if (args.is("--imp-target")) {
      files.imp_target = args.value();
    } else if (args.is("--urdf")) {
      o.urdf = args.value();
    } else if (args.is("--work-us")) {
      o.work_us = args.integer(0, 1000000000);
    } else if (args.is("--cpu")) {
      o.cpu = static_cast<int>(args.integer(-1, 1000000000));
      have_cpu = true;
    } else if (args.is("--phase-us")) {
      o.phase_us = args.integer(-1, 1000000000);
      have_phase = true;
    } else if (args.is("--cyclictest")) {
      o.cyclictest = args.value();
    } else if (args.is("--out")) {
      o.out_dir = args.value();
    } else if (args.flag("--json")) {
      json = true;
    } else {
      args.unknown();
    }
  }
  if (!have_seconds) throw std::invalid_argument("--seconds N is required (imp latency --help)");
  const long cpus = ::sysconf(_SC_NPROCESSORS_ONLN);
  if (!have_cpu) o.cpu = cpus > 0 ? static_cast<int>(cpus - 1) : -1;
  if (cpus > 0 && o.cpu >= cpus) {
    throw std::invalid_argument("--cpu " + std::to_string(o.cpu) + ": this machine has CPUs 0.." +
                                std::to_string(cpus - 1));
  }
  if (o.loop == eval::LoopKind::kProcesses || o.loop == eval::LoopKind::kSim) {
    if (files.scenario_file.empty()) files.scenario_file = source_file("tools/scenarios/default.toml");
    if (files.pipeline_file.empty()) files.pipeline_file = source_file("tools/dryrun/pipeline.toml");
    files.out_dir = o.out_dir.empty() ? "/tmp/imp-latency-processes" : o.out_dir + "/processes";
    o.external_loop = [&files](const eval::LatencyOptions& lo) {
      return run_processes_loop(lo, files);
    };
  }
  if (!have_phase) {
    // Beside the simulator's camera, a distance at which both meet its frames alike.
    const double camera_hz = o.external_loop
                                 ? sim::load_scenario(files.scenario_file).camera.rate_hz
                                 : 0.0;
    o.phase_us = eval::default_phase_us(o.period_us, camera_hz);
  }
  eval::validate_latency_options(o);
  if (!json) {
    std::fprintf(stderr, "imp latency: measuring for %.0f s (loop and cyclictest together)...\n",
                 o.seconds);
  }
  const eval::LatencyRun run = eval::run_latency(o);
  if (json) {
    std::fputs(eval::latency_json(run, o).dump().c_str(), stdout);
  } else {
    std::fputs(eval::format_latency(run, o).c_str(), stdout);
  }
  return run.cyclictest_ran ? 0 : 1;
}

const Registrar kRegistrar({"latency", "wake-up latency of the 200 Hz target loop vs cyclictest",
                            &run_latency});

}  // namespace
}  // namespace imp::cli
