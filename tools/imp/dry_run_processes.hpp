// `imp dry-run --processes`: the dry run as three processes on one PC over loopback DDS, in
// real time — imp sim (world, camera frames published over DDS, actuators on a CAN Unix
// socket), imp host --source dds --publish (the pipeline), imp-target (the controller, its
// telemetry to CSV) — then the run evaluated from the target's telemetry and the scenario's R(t).
#pragma once

#include <string>

#include "tools/dryrun/task_spec.hpp"
#include "tools/eval/latency.hpp"
#include "tools/eval/process.hpp"

namespace imp::cli {

/// imp sim + imp-target + imp host started as child processes (also `imp latency --loop
/// processes`). The target's file is written to DIR/target.toml: the run's own lines (length,
/// CAN socket, DDS input) followed by `target_toml` (e.g. [task], [realtime]).
struct ChainOptions {
  std::string scenario_file;
  std::string pipeline_file;
  std::string out_dir;
  double seconds = 10.0;
  std::string imp_target;  ///< empty: next to this imp in the build tree
  std::string target_toml;
  /// Non-empty: imp host runs in this network namespace (`ip netns exec`, root), the PC side
  /// of a PC–board split; imp sim and imp-target stay in this process's namespace.
  std::string host_netns;
  /// Non-empty: imp host's Cyclone configuration file (CYCLONEDDS_URI); otherwise it inherits
  /// this process's.
  std::string host_dds_file;
  /// false: imp sim and imp-target only (`imp latency --loop sim`); the target then waits for a
  /// patch topology for the whole run.
  bool with_host = true;
};

struct ProcessChain {
  ProcessChain() = default;
  ProcessChain(const ProcessChain&) = delete;
  ProcessChain& operator=(const ProcessChain&) = delete;
  ~ProcessChain();  ///< stops what still runs, removes the socket folder
  /// Starts the three; throws std::runtime_error naming the process that could not start.
  void start(const ChainOptions& options);
  /// Until all three have exited (at most the run length + 60 s), then stops any left.
  void wait(bool progress);
  /// CLOCK_MONOTONIC of sim time 0, from imp sim's output. Throws when it did not print it.
  [[nodiscard]] long long sim_start_ns() const;

  eval::ChildProcess sim, controller, host;
  std::string out;         ///< absolute DIR: sim.out, host.out, target.out, telemetry.csv
  std::string socket_dir;
  double seconds = 0.0;
};

struct ProcessesRun {
  std::string scenario_file;
  std::string pipeline_file;
  dryrun::TaskSpec task;
  std::string out_dir;
  double seconds = -1.0;   ///< < 0: the scenario's run.duration_s
  std::string imp_target;  ///< empty: next to this imp in the build tree
  std::string host_netns, host_dds_file;  ///< as in ChainOptions
  bool quiet = false;
  bool json = false;
};

/// Runs and reports; returns the exit code (0: the run completed and was evaluated).
int run_dry_run_processes(const ProcessesRun& run);

struct ProcessLoopFiles {
  std::string scenario_file, pipeline_file, out_dir, imp_target;
};
/// `imp latency --loop processes`: the three-process run with imp-target in real-time mode
/// ([realtime] sched_fifo, enforced, at options.priority, mlockall, options.cpu) for
/// options.seconds; wake-up and compute times of every tick and the capture → first-use age of
/// every snapshot, from the target's telemetry CSV. With options.loop == kSim (`--loop sim`)
/// the same without imp host: no snapshots, so no capture → use.
[[nodiscard]] eval::LoopResult run_processes_loop(const eval::LatencyOptions& options,
                                                  const ProcessLoopFiles& files);

}  // namespace imp::cli
