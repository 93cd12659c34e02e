// `imp eval`: the paper's experiments reproduced in simulation (`imp eval paper`), or any
// scenario evaluated the same way (`imp eval --scenario FILE`). Every run is an in-process dry
// run on the virtual clock (tools/dryrun/experiment.hpp).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/pipeline/pipeline_config.hpp"
#include "tools/dryrun/batch.hpp"
#include "tools/dryrun/experiment.hpp"
#include "tools/dryrun/run_report.hpp"
#include "tools/dryrun/task_spec.hpp"
#include "tools/eval/metrics.hpp"
#include "tools/eval/paper_tables.hpp"
#include "tools/imp/command.hpp"
#include "tools/report/report.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::cli {
namespace {

constexpr const char* kHelp =
    "usage: imp eval paper [options]\n"
    "       imp eval --scenario FILE [--task FILE] [options]\n"
    "\n"
    "paper: reproduces the paper's evaluation in simulation, each condition one in-process dry\n"
    "run (simulator, host pipeline, controller) on the virtual clock:\n"
    "  Table I   circular and combined paths in the DCS at +3 cm on the still balloon (R = 10\n"
    "            and 11 cm) and the breathing one (0.25 and 0.5 Hz): IMP, DVP, DVPO, Robot\n"
    "  Table II  a circle in the SCS (material points tracked) while breathing at 0.25/0.5 Hz:\n"
    "            tool minus material point per axis\n"
    "  Table III a figure of eight demonstrated in TEACH mode by a simulated person (a spring\n"
    "            on the tool) over the still R = 11 cm balloon, recorded in the SCS, replayed on\n"
    "            R = 10 cm and while breathing at 0.25 and 0.5 Hz: IMP and Robot\n"
    "  Fig. 12   the offset ramped from +1 cm down to -6 cm on the still R_min and R_max balloon\n"
    "            and while breathing, at two stiffness levels: the contact force\n"
    "Prints every table beside the paper's figures and the goals of DESIGN.md section 9, and\n"
    "writes DIR/summary.md, DIR/results.json and the plots.\n"
    "--scenario: one scenario (and task) evaluated like a Table I column.\n"
    "\n"
    "options:\n"
    "  --out DIR          report folder (default: eval-report)\n"
    "  --seconds N        simulated seconds per run (default: 20; Fig. 12 runs: 18)\n"
    "  --only LIST        paper: comma-separated parts to run: table1,table2,table3,fig12\n"
    "  --pipeline FILE    host pipeline TOML (default tools/dryrun/pipeline.toml)\n"
    "  --controller FILE  controller TOML, table [controller] (default: built-in;\n"
    "                     docs/configuration.md; Fig. 12 sets the normal stiffness itself)\n"
    "  --jobs N           paper: runs at a time, each on its own thread (default: the online\n"
    "                     CPUs, at most 4; every run is deterministic, so N changes only the\n"
    "                     wall time)\n"
    "  --json             print results.json to stdout instead of the tables\n"
    "  --no-plots         no PNG plots\n"
    "  --quiet            no progress lines\n"
    "  -h, --help         this text\n";

sim::Scenario condition_scenario(const sim::Scenario& base, double still_radius_m,
                                 double frequency_hz) {
  sim::Scenario s = base;
  char name[64];
  if (still_radius_m > 0.0) {
    s.object.motion = sim::ObjectMotion::kStill;
    s.object.still_radius_m = still_radius_m;
    std::snprintf(name, sizeof name, "still-R%.2f", still_radius_m);
  } else {
    s.object.motion = sim::ObjectMotion::kDeforming;
    s.object.frequency_hz = frequency_hz;
    std::snprintf(name, sizeof name, "deforming-%gHz", frequency_hz);
  }
  s.name = name;
  return s;
}

struct Runner {
  host::PipelineConfig pipeline;
  control::ControllerConfig controller;
  double seconds = 20.0;
  bool quiet = false;
  int workers = dryrun::default_batch_workers();
};

/// One run of the paper's evaluation. `store` receives the result (one call at a time).
dryrun::BatchJob make_job(const sim::Scenario& scenario, const control::Task& task,
                          const std::string& what, bool baselines, double seconds,
                          std::function<void(dryrun::ExperimentResult&&)> store) {
  dryrun::BatchJob job;
  job.label = what + " " + scenario.name;
  job.scenario = scenario;
  job.task = task;
  job.baselines = baselines;
  job.seconds = seconds;
  job.done = [store = std::move(store)](dryrun::ExperimentResult&& r) {
    store(std::move(r));
    return std::vector<dryrun::BatchJob>{};
  };
  return job;
}

/// Table III, the demonstration: a person guides the arm in TEACH mode over the still
/// R = 11 cm balloon along a three-petal loop around the pole at +3 cm (a spring-damper hand;
/// the controller records the tool path in the SCS through the inverse map). When it is done,
/// its recording, as an SCS task, is replayed on the still R = 10 cm balloon and while
/// breathing at 0.25 and 0.5 Hz (the follow-up jobs). Results go to `paper`, `table3_text`.
dryrun::BatchJob table3_job(const sim::Scenario& base, report::PaperReport& paper,
                            std::string& table3_text) {
  const sim::Scenario demo_scene = condition_scenario(base, 0.11, 0.0);
  const Eigen::Vector3d centre(base.object.center_base_m[0], base.object.center_base_m[1],
                               base.object.center_base_m[2]);
  const double radius = demo_scene.object.still_radius_m, offset = 0.03;
  auto demo = std::make_shared<dryrun::Demonstration>();
  demo->start_s = 3.0;
  demo->duration_s = 16.0;
  // Geodesic polar coordinates about the pole: ρ between 1.5 and 2.5 cm, three petals, one
  // turn in 16 s (about 0.9 cm/s), starting where the hold task below puts the tool. It stays
  // within the paper's circle, well inside the patch (it covers the disc of 3.5 cm; points
  // beyond its rim would be clamped onto it, and the replays print how many), and away from
  // the pole, where φ is ill-conditioned.
  const double w = 2.0 * std::numbers::pi / demo->duration_s;
  demo->hand_path = [=](double t) {
    const double rho = 0.02 + 0.005 * std::sin(3.0 * w * t), psi = w * t;
    const double theta = rho / radius;
    const Eigen::Vector3d dir(std::sin(theta) * std::cos(psi), std::sin(theta) * std::sin(psi),
                              std::cos(theta));
    return Eigen::Vector3d(centre + (radius + offset) * dir);
  };
  // Before the demonstration the controller holds the tool over the loop's start point (a
  // circle so slow that it does not move): the person takes the arm from there.
  dryrun::TaskSpec hold;
  hold.radius_m = 0.02;
  hold.lap_time_s = 600.0;
  hold.offset_m = offset;

  dryrun::BatchJob job;
  job.label = "Table III demonstration " + demo_scene.name;
  job.scenario = demo_scene;
  job.task = dryrun::build_task(hold);
  job.seconds = demo->start_s + demo->duration_s + 0.5;
  job.demonstration = demo;
  job.done = [base, demo, demo_scene, &paper, &table3_text](dryrun::ExperimentResult&& r) {
    std::vector<dryrun::BatchJob> replays;
    const dryrun::DemonstrationResult& rec = *r.demonstration;
    char line[512];
    std::snprintf(line, sizeof line,
                  "demonstration on %s: %zu points recorded over %.1f s (%zu dropped)%s%s\n",
                  demo_scene.name.c_str(), rec.recorded, rec.recorded_s, rec.dropped,
                  rec.error.empty() ? "" : "; ", rec.error.c_str());
    table3_text = line;
    std::string notes =
        "Table III: the demonstration is made by a simulated person: a spring-damper (" +
        std::to_string(static_cast<int>(demo->stiffness_n_per_m)) +
        " N/m) from the hand to the tool tip, the hand moving along a three-petal loop around "
        "the pole (geodesic radius 1.5–2.5 cm, one turn in 16 s) at +3 cm over the still "
        "R = 11 cm balloon, while the controller is in TEACH (gravity compensation only) and "
        "records the tool path in the SCS. The recording is replayed as an SCS task on each "
        "column's balloon (whose SCS is made at its own first frame); the errors are those of "
        "Table I (IMP: the planned pose, Robot: the arm) against the recorded point's material "
        "point at the recorded offset.\n\n";
    if (!rec.recording.empty()) {
      const eval::RunMetrics m = eval::evaluate_run(rec.recording);
      const eval::TrackMetrics& t = m.track(eval::Track::kRobot);
      std::snprintf(line, sizeof line,
                    "recording error (recorded SCS point mapped back on the true surface vs the "
                    "tool's true position, %zu points): r RMSE %.3f cm (max %.3f), θ RMSE %.3f "
                    "(max %.3f), φ RMSE %.3f (max %.3f) ×10⁻² rad\n",
                    t.r_m.count, 100.0 * t.r_m.rmse, 100.0 * t.r_m.max_abs,
                    100.0 * t.theta_rad.rmse, 100.0 * t.theta_rad.max_abs,
                    100.0 * t.phi_rad.rmse, 100.0 * t.phi_rad.max_abs);
      table3_text += line;
      notes += std::string("The ") + line + "\n";
    }
    if (!rec.error.empty()) {
      notes += "The demonstration gave no task (" + rec.error + "): the replays were not run.\n";
      paper.notes_markdown += notes;
      table3_text += "replays not run: " + rec.error + "\n";
      return replays;
    }
    paper.notes_markdown += notes;
    for (std::size_t c = 0; c < eval::paper::kTable3Conditions; ++c) {
      const auto& col = eval::paper::kTable3Columns[c];
      replays.push_back(make_job(condition_scenario(base, col.still_radius_m, col.frequency_hz),
                                 rec.task, "Table III replay", false, 2.0 + rec.recorded_s,
                                 [&paper, &table3_text, c](dryrun::ExperimentResult&& rr) {
                                   paper.table3.conditions[c] = eval::evaluate_run(rr.samples);
                                   char l[160];
                                   std::snprintf(l, sizeof l,
                                                 "replay %s: %zu ticks evaluated, %llu path "
                                                 "points clamped onto the patch rim\n",
                                                 eval::paper::kTable3Columns[c].label,
                                                 rr.samples.size(),
                                                 static_cast<unsigned long long>(
                                                     rr.ticks.planner_outside));
                                   table3_text += l;
                                 }));
    }
    return replays;
  };
  return job;
}

int run_paper(const std::vector<std::string>& parts, Runner& runner, const std::string& out_dir,
              bool json, bool plots) {
  auto want = [&](const char* p) {
    if (parts.empty()) return true;
    for (const auto& x : parts) {
      if (x == p) return true;
    }
    return false;
  };
  const sim::Scenario base = sim::load_scenario(source_file("tools/scenarios/default.toml"));
  report::PaperReport paper;
  const int total = (want("table1") ? 8 : 0) + (want("table2") ? 2 : 0) +
                    (want("table3") ? 4 : 0) + (want("fig12") ? 8 : 0);
  if (total == 0) {
    throw std::invalid_argument("--only: nothing to run (table1,table2,table3,fig12)");
  }
  std::string table3_text = "not run\n";
  std::vector<dryrun::BatchJob> jobs;

  // The demonstration first: its replays follow it.
  if (want("table3")) jobs.push_back(table3_job(base, paper, table3_text));
  if (want("table1")) {
    for (std::size_t c = 0; c < eval::paper::kTable1Conditions; ++c) {
      const auto& col = eval::paper::kTable1Columns[c];
      dryrun::TaskSpec task;
      task.kind = col.path == eval::paper::PathKind::kCircle ? dryrun::PathKind::kCircle
                                                             : dryrun::PathKind::kCombined;
      jobs.push_back(make_job(condition_scenario(base, col.still_radius_m, col.frequency_hz),
                              dryrun::build_task(task), col.label, true, runner.seconds,
                              [&paper, c](dryrun::ExperimentResult&& r) {
                                paper.table1.conditions[c] = eval::evaluate_run(r.samples);
                              }));
    }
  }
  if (want("table2")) {
    for (std::size_t c = 0; c < eval::paper::kTable2Conditions; ++c) {
      const auto& col = eval::paper::kTable2Columns[c];
      dryrun::TaskSpec task;
      task.space = geo::Space::kScs;
      jobs.push_back(make_job(condition_scenario(base, 0.0, col.frequency_hz),
                              dryrun::build_task(task), col.label, false, runner.seconds,
                              [&paper, c](dryrun::ExperimentResult&& r) {
                                paper.table2.conditions[c] =
                                    eval::evaluate_point_tracking(r.samples, eval::Track::kRobot);
                              }));
    }
  }
  // Fig. 12: per stiffness level, the still R_min and R_max runs and the two breathing ones.
  const double stiffness[2] = {300.0, 600.0};
  const double frequencies[2] = {0.25, 0.5};
  std::vector<eval::ForceSample> force[2][4];
  if (want("fig12")) {
    const double fig_seconds = std::min(runner.seconds, 18.0);
    for (int k = 0; k < 2; ++k) {
      dryrun::TaskSpec task;
      task.offset_m = 0.01;
      task.ramp_rate_m_per_s = -0.005;
      task.ramp_delay_s = 2.0;
      task.ramp_min_m = -0.06;
      task.gains.k_translation_n_per_m.z() = stiffness[k];
      const control::Task t = dryrun::build_task(task);
      const sim::Scenario scenes[4] = {condition_scenario(base, base.object.r_min_m, 0.0),
                                       condition_scenario(base, base.object.r_max_m, 0.0),
                                       condition_scenario(base, 0.0, frequencies[0]),
                                       condition_scenario(base, 0.0, frequencies[1])};
      for (int i = 0; i < 4; ++i) {
        jobs.push_back(make_job(scenes[i], t, "Fig. 12", false, fig_seconds,
                                [&force, k, i](dryrun::ExperimentResult&& r) {
                                  force[k][i] = std::move(r.force);
                                }));
      }
    }
  }

  dryrun::BatchOptions batch;
  batch.workers = runner.workers;
  batch.expected_jobs = total;
  batch.progress = !runner.quiet;
  const auto wall0 = std::chrono::steady_clock::now();
  dryrun::run_batch(std::move(jobs), runner.pipeline, runner.controller, batch);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  if (want("fig12")) {
    const double limit = runner.controller.safety.contact_force_limit_n;
    for (int k = 0; k < 2; ++k) {
      report::ForcePanel panel;
      char title[64];
      std::snprintf(title, sizeof title, "k_z = %.0f N/m", stiffness[k]);
      panel.title = title;
      panel.still_rmin = std::move(force[k][0]);
      panel.still_rmax = std::move(force[k][1]);
      for (int f = 0; f < 2; ++f) {
        panel.deforming.push_back(std::move(force[k][2 + f]));
        panel.deforming_labels.push_back(f == 0 ? "0.25 Hz" : "0.5 Hz");
        panel.results.push_back(eval::check_force_band(panel.still_rmin, panel.still_rmax,
                                                       panel.deforming.back(), limit, 0.25));
        paper.goals.push_back(eval::paper::check_force_goal(
            panel.results.back(),
            (std::string(title) + " " + panel.deforming_labels.back()).c_str()));
      }
      paper.force.push_back(std::move(panel));
    }
    paper.force_limit_n = limit;
  }
  for (auto& g : eval::paper::check_table1_goals(paper.table1)) paper.goals.push_back(g);
  for (auto& g : eval::paper::check_table2_goals(paper.table2)) paper.goals.push_back(g);
  if (want("table3")) {
    for (auto& g : eval::paper::check_table3_goals(paper.table3)) paper.goals.push_back(g);
    table3_text += eval::paper::format_table3(paper.table3);
  }
  char timing[160];
  std::snprintf(timing, sizeof timing, "%d runs in %.0f s wall on %d worker thread%s\n", total,
                wall_s, runner.workers, runner.workers == 1 ? "" : "s");
  paper.notes_markdown += timing;

  report::PlotOptions po;
  po.enabled = plots;
  const report::ReportFiles files = report::write_paper_report(out_dir, paper, po);
  std::string text = "Table I (simulated [paper]):\n" + eval::paper::format_table1(paper.table1) +
                     "\nTable II (simulated [paper]):\n" + eval::paper::format_table2(paper.table2) +
                     "\nTable III (simulated [paper]):\n" + table3_text +
                     "\nGoals (DESIGN.md section 9):\n" + eval::paper::format_goals(paper.goals) +
                     "\n" + timing;
  if (json) {
    std::ifstream in(out_dir + "/results.json");
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fputs(content.c_str(), stdout);
  } else {
    std::fputs(text.c_str(), stdout);
    std::printf("\nreport: %s/summary.md%s\n", out_dir.c_str(),
                files.plots_made ? " (with plots)" : (" (no plots: " + files.plot_message + ")").c_str());
  }
  return 0;
}

int run_eval(int argc, char** argv) {
  std::string scenario_file, task_file, out_dir = "eval-report";
  std::string pipeline_file = source_file("tools/dryrun/pipeline.toml");
  std::string controller_file;
  std::vector<std::string> parts;
  bool paper = false, json = false, plots = true;
  Runner runner;
  ArgReader args(argc, argv, "imp eval");
  while (args.next()) {
    if (args.help()) {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (args.first() && args.is("paper")) {
      paper = true;
    } else if (args.is("--scenario")) {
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
      runner.seconds = args.number(0.001, 3600.0);
    } else if (args.is("--only")) {
      const std::string list = args.value();
      std::size_t start = 0;
      while (start <= list.size()) {
        const std::size_t comma = list.find(',', start);
        const std::string item = list.substr(start, comma - start);
        if (item != "table1" && item != "table2" && item != "table3" && item != "fig12") {
          args.fail("--only: unknown part '" + item + "' (table1, table2, table3, fig12)");
        }
        parts.push_back(item);
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else if (args.flag("--json")) {
      json = true;
    } else if (args.flag("--no-plots")) {
      plots = false;
    } else if (args.is("--jobs")) {
      runner.workers = static_cast<int>(args.integer(1, 64));
    } else if (args.flag("--quiet")) {
      runner.quiet = true;
    } else {
      args.unknown();
    }
  }
  runner.pipeline = host::load_pipeline_config(pipeline_file);
  if (!controller_file.empty()) runner.controller = dryrun::load_controller_config(controller_file);
  if (paper) {
    if (!scenario_file.empty()) throw std::invalid_argument("paper and --scenario exclude each other");
    return run_paper(parts, runner, out_dir, json, plots);
  }
  if (scenario_file.empty()) {
    throw std::invalid_argument("say what to evaluate: imp eval paper, or --scenario FILE");
  }
  const sim::Scenario scenario = sim::load_scenario(scenario_file);
  const dryrun::TaskSpec task = task_file.empty() ? dryrun::TaskSpec{} : dryrun::load_task_spec(task_file);
  dryrun::ExperimentOptions options;
  options.duration_s = runner.seconds;
  if (!runner.quiet) {
    options.progress = [&scenario](double t, double d) {
      std::fprintf(stderr, "\rimp eval: %s %5.1f / %.1f s", scenario.name.c_str(), t, d);
      std::fflush(stderr);
    };
  }
  const dryrun::ExperimentResult r =
      dryrun::run_experiment(scenario, task, runner.pipeline, runner.controller, options);
  if (!runner.quiet) std::fputs("\n", stderr);
  const dryrun::EvaluatedRun run = dryrun::evaluate(scenario, task, options, r);
  const report::ReportFiles files =
      dryrun::write_report(out_dir, "Evaluation — " + scenario.name, scenario, r, run, plots);
  if (json) {
    std::fputs((run.json.dump(2) + "\n").c_str(), stdout);
  } else {
    std::fputs(run.text.c_str(), stdout);
    std::printf("\nreport: %s/summary.md\n", files.dir.c_str());
  }
  return 0;
}

const Registrar kRegistrar{{"eval", "the paper's tables reproduced in simulation, or one scenario",
                            run_eval}};

}  // namespace
}  // namespace imp::cli
