#include "tools/imp/dry_run_processes.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "shared/rt/clock.hpp"
#include "tools/dryrun/experiment.hpp"
#include "tools/eval/metrics.hpp"
#include "tools/eval/paper_tables.hpp"
#include "tools/eval/process.hpp"
#include "tools/report/report.hpp"
#include "tools/sim/balloon.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::cli {
namespace {

namespace fs = std::filesystem;

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program (/proc/self/exe)");
  return p.string();
}

/// The lines of `text` that contain `needle`.
std::string lines_with(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.find(needle) != std::string::npos) out += line + "\n";
  }
  return out;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

Eigen::Vector3d axis_of(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix().col(2);
}

struct Telemetry {
  std::vector<eval::Sample> samples;
  std::size_t ticks = 0;
  std::size_t tracking = 0;
};

/// The evaluated ticks of the target's telemetry CSV: TRACKING, not blending, path running.
Telemetry read_telemetry(const std::string& path, const sim::Scenario& scenario,
                         long long sim_start_ns, geo::Space space) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the target's telemetry");
  std::string line;
  std::getline(in, line);  // header
  const sim::Balloon balloon(scenario.object);
  const auto& c = scenario.object.center_base_m;
  Telemetry t;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_csv(line);
    if (f.size() != 27) continue;
    ++t.ticks;
    if (f[1] != "TRACKING") continue;
    ++t.tracking;
    if (f[2] != "0" || f[3] != "0") continue;
    std::vector<double> v(f.size(), 0.0);
    for (std::size_t i = 4; i < f.size(); ++i) v[i] = std::strtod(f[i].c_str(), nullptr);
    eval::Sample s;
    s.t_s = 1e-9 * static_cast<double>(std::strtoll(f[0].c_str(), nullptr, 10) - sim_start_ns);
    if (s.t_s < 0.0) continue;
    s.radius_m = balloon.radius_m(s.t_s);
    s.centre_m = Eigen::Vector3d(c[0], c[1], c[2]);
    s.uv_m = Eigen::Vector2d(v[5], v[6]);
    s.space = space == geo::Space::kDcs ? eval::Space::kDcs : eval::Space::kScs;
    s.offset_m = v[21];
    s.poses[static_cast<std::size_t>(eval::Track::kImp)] =
        eval::ToolPose{Eigen::Vector3d(v[7], v[8], v[9]), axis_of(v[10], v[11], v[12], v[13])};
    s.poses[static_cast<std::size_t>(eval::Track::kRobot)] =
        eval::ToolPose{Eigen::Vector3d(v[14], v[15], v[16]), axis_of(v[17], v[18], v[19], v[20])};
    t.samples.push_back(std::move(s));
  }
  return t;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

ProcessChain::~ProcessChain() {
  host.stop();
  controller.stop(3.0);
  sim.stop();
  std::error_code ec;
  if (!socket_dir.empty()) fs::remove_all(socket_dir, ec);
}

void ProcessChain::start(const ChainOptions& o) {
  const std::string imp = self_exe();
  if (!o.host_netns.empty()) {
    if (o.host_netns.find('/') != std::string::npos || o.host_netns == "." ||
        o.host_netns == "..") {
      throw std::invalid_argument("--host-netns '" + o.host_netns +
                                  "': a namespace name, not a path");
    }
    if (::access(("/run/netns/" + o.host_netns).c_str(), F_OK) != 0) {
      throw std::invalid_argument("--host-netns '" + o.host_netns +
                                  "': no such network namespace (/run/netns/" + o.host_netns +
                                  "; create it with `ip netns add " + o.host_netns + "`)");
    }
    if (::geteuid() != 0) {
      throw std::invalid_argument("--host-netns needs root (ip netns exec)");
    }
  }
  if (!o.host_dds_file.empty() && ::access(o.host_dds_file.c_str(), R_OK) != 0) {
    throw std::invalid_argument("--host-dds '" + o.host_dds_file + "': cannot read it");
  }
  const std::string target =
      o.imp_target.empty()
          ? (fs::path(imp).parent_path().parent_path() / "target" / "app" / "imp-target").string()
          : o.imp_target;
  if (::access(target.c_str(), X_OK) != 0) {
    throw std::runtime_error("imp-target not found at '" + target + "' (build it, or --imp-target)");
  }
  fs::create_directories(o.out_dir);
  out = fs::absolute(o.out_dir).string();
  // Unix socket paths are short (108 bytes): the socket lives in a private /tmp folder.
  std::string tmpl = (fs::temp_directory_path() / "imp-processes-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  socket_dir = tmpl;
  const std::string socket = tmpl + "/can.sock";
  seconds = o.seconds;

  char head[512];
  std::snprintf(head, sizeof head,
                "# written by imp (three-process run)\nseconds = %.1f\nstatus_period = 1.0\n"
                "can = \"unix:%s\"\n[input]\nsource = \"dds\"\n[link]\nmax_clock_offset = 0.5\n"
                "# The simulator's actuators are a normal-priority process on a shared PC: its\n"
                "# replies can be later than a real bus's (default 0.05 s).\n"
                "[controller.safety]\ncan_timeout = 0.25\n",
                o.seconds + 1.5, socket.c_str());
  write_text(out + "/target.toml", std::string(head) + o.target_toml);

  std::string error;
  if (!sim.start({imp, "sim", "--scenario", o.scenario_file, "--can-socket", socket,
                  "--publish-frames", "--seconds", std::to_string(o.seconds + 3.0),
                  "--connect-timeout", "20", "--quiet"},
                 out + "/sim.out", out + "/sim.out", error)) {
    throw std::runtime_error("imp sim: " + error);
  }
  for (int i = 0; i < 200 && ::access(socket.c_str(), F_OK) != 0; ++i) {
    if (sim.wait_for(0.05)) break;
  }
  if (::access(socket.c_str(), F_OK) != 0) {
    throw std::runtime_error("imp sim did not open its CAN socket (see " + out + "/sim.out)");
  }
  if (!controller.start({target, "--config", out + "/target.toml", "--telemetry",
                         out + "/telemetry.csv"},
                        out + "/target.out", out + "/target.out", error)) {
    throw std::runtime_error("imp-target: " + error);
  }
  if (!o.with_host) return;
  std::vector<std::string> host_argv;
  if (!o.host_netns.empty()) {
    // `ip netns exec` and `env` exec the command in turn: the child's pid stays imp host's.
    host_argv = {"ip", "netns", "exec", o.host_netns};
  }
  if (!o.host_dds_file.empty()) {
    host_argv.insert(host_argv.end(),
                     {"env", "CYCLONEDDS_URI=file://" + fs::absolute(o.host_dds_file).string()});
  }
  host_argv.insert(host_argv.end(),
                   {imp, "host", "--source", "dds", "--config", o.pipeline_file, "--publish",
                    "--quiet", "--seconds", std::to_string(o.seconds), "--out",
                    out + "/snapshots.bin",
                    // The run's length bounds it; a link outage must not end it.
                    "--frame-timeout", "20"});
  if (!host.start(host_argv, out + "/host.out", out + "/host.out", error)) {
    throw std::runtime_error("imp host: " + error);
  }
}

void ProcessChain::wait(bool progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const double limit_s = seconds + 60.0;
  while (sim.running() || controller.running() || host.running()) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t > limit_s) break;
    if (progress) {
      std::fprintf(stderr, "\rimp: processes %5.1f s (run %.0f s): sim %s, target %s, host %s ",
                   t, seconds, sim.running() ? "running" : "done",
                   controller.running() ? "running" : "done", host.running() ? "running" : "done");
      std::fflush(stderr);
    }
    (void)sim.wait_for(0.0);
    (void)controller.wait_for(0.0);
    (void)host.wait_for(0.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (progress) std::fputs("\n", stderr);
  host.stop();
  controller.stop(3.0);
  sim.stop();
}

long long ProcessChain::sim_start_ns() const {
  const std::string sim_out = eval::read_file(out + "/sim.out");
  long long start = 0;
  if (const std::size_t at = sim_out.find("sim time 0 at monotonic "); at != std::string::npos) {
    start = std::strtoll(sim_out.c_str() + at + 24, nullptr, 10);
  }
  if (start <= 0) {
    throw std::runtime_error("imp sim did not report its clock (see " + out + "/sim.out):\n" +
                             sim_out);
  }
  return start;
}

int run_dry_run_processes(const ProcessesRun& run) {
  const sim::Scenario scenario = sim::load_scenario(run.scenario_file);
  if (run.task.kind != dryrun::PathKind::kCircle || run.task.ramp_rate_m_per_s != 0.0) {
    throw std::invalid_argument(
        "--processes runs circle tasks at a constant offset (the target's [task] file)");
  }
  if (run.task.space == geo::Space::kScs) {
    throw std::invalid_argument("--processes evaluates DCS tasks only (no SCS material points)");
  }
  const double seconds = run.seconds > 0.0 ? run.seconds : scenario.run.duration_s;
  char task_toml[512];
  std::snprintf(task_toml, sizeof task_toml,
                "[task]\nkind = \"circle\"\nspace = \"dcs\"\nradius = %.6f\nspeed = %.6f\n"
                "offset = %.6f\n",
                run.task.radius_m, run.task.speed_m_s(), run.task.offset_m);
  ChainOptions co;
  co.scenario_file = run.scenario_file;
  co.pipeline_file = run.pipeline_file;
  co.out_dir = run.out_dir;
  co.seconds = seconds;
  co.imp_target = run.imp_target;
  co.target_toml = task_toml;
  co.host_netns = run.host_netns;
  co.host_dds_file = run.host_dds_file;
  ProcessChain chain;
  chain.start(co);
  if (!run.quiet) {
    std::fprintf(stderr,
                 "imp dry-run --processes: imp sim, imp-target and imp host running (outputs in "
                 "%s)\n",
                 chain.out.c_str());
  }
  chain.wait(!run.quiet);
  const std::string& out = chain.out;
  eval::ChildProcess& sim = chain.sim;
  eval::ChildProcess& controller = chain.controller;
  eval::ChildProcess& host = chain.host;
  const std::string sim_out = eval::read_file(out + "/sim.out");
  const std::string target_out = eval::read_file(out + "/target.out");
  const std::string host_out = eval::read_file(out + "/host.out");
  const long long sim_start = chain.sim_start_ns();
  const Telemetry tel = read_telemetry(out + "/telemetry.csv", scenario, sim_start, run.task.space);
  const eval::RunMetrics metrics = eval::evaluate_run(tel.samples);

  std::string text;
  char line[256];
  const std::string link = run.host_netns.empty()
                               ? std::string("over DDS")
                               : "over DDS, imp host in network namespace " + run.host_netns;
  std::snprintf(line, sizeof line,
                "%s as three processes %s in real time, %.0f s (exit codes: sim %d, target %d, "
                "host %d)\n",
                scenario.name.c_str(), link.c_str(), seconds, sim.exit_code(),
                controller.exit_code(), host.exit_code());
  text += line;
  text += "imp sim:    " + lines_with(sim_out, "simulated,") + "            " +
          lines_with(sim_out, "published");
  text += "imp host:   " + lines_with(host_out, "imp host:") + lines_with(host_out, "camera over") +
          lines_with(host_out, "  total ");
  text += "imp-target: " + lines_with(target_out, "  modes:") + lines_with(target_out, "capture") +
          lines_with(target_out, "wake-up") + lines_with(target_out, "link:");
  std::snprintf(line, sizeof line,
                "telemetry: %zu ticks, %zu TRACKING, %zu evaluated (TRACKING, not blending)\n\n",
                tel.ticks, tel.tracking, tel.samples.size());
  text += line;
  text += "IMP: the planned pose; Robot: the pose the target's forward kinematics gives from the\n"
          "actuators' replies; both against the true surface at the scenario's R(t).\n";
  text += eval::paper::format_run(metrics, dryrun::paper_condition(scenario, run.task));
  write_text(out + "/summary.md", "# Dry run as processes — " + scenario.name + "\n\n" + text);
  report::Json j = report::Json::object();
  j.set("kind", "dry-run-processes");
  j.set("scenario", scenario.name);
  j.set("seconds", seconds);
  j.set("evaluated_ticks", tel.samples.size());
  j.set("metrics", report::metrics_json(metrics));
  write_text(out + "/results.json", j.dump(2) + "\n");
  if (run.json) {
    std::fputs((j.dump(2) + "\n").c_str(), stdout);
  } else {
    std::fputs(text.c_str(), stdout);
    std::printf("\nreport: %s/summary.md (process outputs: sim.out, host.out, target.out, "
                "telemetry.csv)\n",
                out.c_str());
  }
  const bool ok = sim.exit_code() == 0 && controller.exit_code() == 0 && host.exit_code() == 0 &&
                  !tel.samples.empty();
  return ok ? 0 : 1;
}

}  // namespace imp::cli

namespace imp::cli {

eval::LoopResult run_processes_loop(const eval::LatencyOptions& o, const ProcessLoopFiles& files) {
  const bool with_host = o.loop != eval::LoopKind::kSim;
  char rt[512];
  std::snprintf(rt, sizeof rt,
                "[realtime]\nsched_fifo = true\nenforce_sched_fifo = true\npriority = %d\n"
                "lock_memory = true\ncpu = %d\ncpu_latency_us = 0\nphase_us = %lld\n",
                o.priority, o.cpu, static_cast<long long>(o.loop_phase_us));
  ChainOptions co;
  co.scenario_file = files.scenario_file;
  co.pipeline_file = files.pipeline_file;
  co.out_dir = files.out_dir;
  // Long enough to cover cyclictest's whole run, which may start up to a second late (aligned).
  co.seconds = o.window_end_ns > o.window_start_ns
                   ? std::max(o.seconds, 1e-9 * static_cast<double>(o.window_end_ns -
                                                                    rt::monotonic_ns()))
                   : o.seconds;
  co.imp_target = files.imp_target;
  co.target_toml = rt;
  co.with_host = with_host;
  if (o.period_us != 5000) {
    throw std::invalid_argument(std::string("--loop ") + (with_host ? "processes" : "sim") +
                                " runs imp-target at its 200 Hz (--period-us 5000)");
  }
  ProcessChain chain;
  chain.start(co);
  chain.wait(false);
  if (chain.controller.exit_code() != 0) {
    throw std::runtime_error("imp-target exited with " +
                             std::to_string(chain.controller.exit_code()) + ":\n" +
                             eval::read_file(chain.out + "/target.out"));
  }
  std::ifstream in(chain.out + "/telemetry.csv");
  if (!in) throw std::runtime_error(chain.out + "/telemetry.csv: cannot read");
  std::string line;
  std::getline(in, line);
  std::vector<std::int64_t> wake, compute, capture;
  unsigned long long last_sequence = 0;
  std::size_t outside = 0;  // ticks before or after cyclictest's run
  const bool windowed = o.window_end_ns > o.window_start_ns;
  eval::LoopResult r;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_csv(line);
    if (f.size() != 27) continue;
    const long long t = std::strtoll(f[0].c_str(), nullptr, 10);
    if (windowed && (t < o.window_start_ns || t > o.window_end_ns)) {
      ++outside;
      continue;
    }
    const long long age = std::strtoll(f[22].c_str(), nullptr, 10);
    const unsigned long long seq = std::strtoull(f[24].c_str(), nullptr, 10);
    const long long w = std::strtoll(f[25].c_str(), nullptr, 10);
    const long long c = std::strtoll(f[26].c_str(), nullptr, 10);
    if (w >= 0) {
      wake.push_back(w);
      if (w > o.period_us * 1000) ++r.missed_deadlines;
    }
    compute.push_back(c);
    if (seq != 0 && seq != last_sequence && age >= 0) capture.push_back(age);
    last_sequence = seq;
  }
  r.wake = eval::stats_from_samples_ns(std::move(wake), o.histogram_max_us);
  r.compute = eval::stats_from_samples_ns(std::move(compute), o.histogram_max_us);
  r.notes = lines_with(eval::read_file(chain.out + "/target.out"), "real-time:");
  if (!r.notes.empty() && r.notes.back() == '\n') r.notes.pop_back();
  if (windowed) {
    r.notes += (r.notes.empty() ? "" : "; ") + std::to_string(outside) +
               " ticks outside cyclictest's run (imp-target starts after it and stops after it) "
               "not counted";
  }
  if (!with_host) {
    r.label = "imp-target as its own process (SCHED_FIFO, mlockall) beside imp sim in another "
              "(actuators on the CAN socket, camera frames published, no host: WAIT_TOPOLOGY); "
              "outputs in " + chain.out;
    return r;
  }
  r.label = "imp-target as its own process (SCHED_FIFO, mlockall) in the three-process run: "
            "imp sim publishing camera frames, imp host --source dds --publish; outputs in " +
            chain.out;
  r.capture_to_use = eval::stats_from_samples_ns(std::move(capture), o.histogram_max_us);
  const std::string sim_out = eval::read_file(chain.out + "/sim.out");
  const std::string host_out = eval::read_file(chain.out + "/host.out");
  // The host's lines start with two spaces: "  camera frame age …", "  total  MEDIAN  P99".
  std::string age = lines_with(host_out, "  camera frame age");
  if (!age.empty()) age = "imp host: " + age.substr(2);
  double total_median = 0.0, total_p99 = 0.0;
  char total[160] = "";
  if (std::sscanf(lines_with(host_out, "  total ").c_str(), " total %lf %lf", &total_median,
                  &total_p99) == 2) {
    std::snprintf(total, sizeof total,
                  "imp host: frame taken -> snapshot out: median %.2f ms, p99 %.2f ms\n",
                  total_median, total_p99);
  }
  r.chain = lines_with(sim_out, "capture -> published") + age + total;
  return r;
}

}  // namespace imp::cli
