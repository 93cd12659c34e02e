// `imp eval`: the paper's experiments reproduced in simulation (`imp eval paper`), or any
// scenario evaluated the same way (`imp eval --scenario FILE`). Every run is an in-process dry
// run on the virtual clock (tools/dryrun/experiment.hpp).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/pipeline/pipeline_config.hpp"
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
    "  Fig. 12   the offset ramped from +1 cm down to -6 cm on the still R_min and R_max balloon\n"
    "            and while breathing, at two stiffness levels: the contact force\n"
    "Prints every table beside the paper's figures and the goals of DESIGN.md section 9, and\n"
    "writes DIR/summary.md, DIR/results.json and the plots.\n"
    "--scenario: one scenario (and task) evaluated like a Table I column.\n"
    "\n"
    "options:\n"
    "  --out DIR          report folder (default: eval-report)\n"
    "  --seconds N        simulated seconds per run (default: 20; Fig. 12 runs: 18)\n"
    "  --only LIST        paper: comma-separated parts to run: table1,table2,fig12\n"
    "  --pipeline FILE    host pipeline TOML (default tools/dryrun/pipeline.toml)\n"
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
  int index = 0;
  int total = 0;

  dryrun::ExperimentResult run(const sim::Scenario& scenario, const dryrun::TaskSpec& task,
                               const char* what, bool baselines, double run_seconds) {
    ++index;
    dryrun::ExperimentOptions options;
    options.duration_s = run_seconds;
    options.baselines = baselines;
    if (!quiet) {
      const int i = index, n = total;
      const std::string label = std::string(what) + " " + scenario.name;
      options.progress = [i, n, label](double t, double d) {
        std::fprintf(stderr, "\rimp eval: run %d/%d %-40s %5.1f / %.1f s", i, n, label.c_str(),
                     t, d);
        std::fflush(stderr);
      };
    }
    dryrun::ExperimentResult r =
        dryrun::run_experiment(scenario, task, pipeline, controller, options);
    if (!quiet) std::fputs("\n", stderr);
    return r;
  }
};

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
  runner.total = (want("table1") ? 8 : 0) + (want("table2") ? 2 : 0) + (want("fig12") ? 8 : 0);
  if (runner.total == 0) throw std::invalid_argument("--only: nothing to run (table1,table2,fig12)");
  report::Json runs = report::Json::array();

  if (want("table1")) {
    for (std::size_t c = 0; c < eval::paper::kTable1Conditions; ++c) {
      const auto& col = eval::paper::kTable1Columns[c];
      const sim::Scenario sc = condition_scenario(base, col.still_radius_m, col.frequency_hz);
      dryrun::TaskSpec task;
      task.kind = col.path == eval::paper::PathKind::kCircle ? dryrun::PathKind::kCircle
                                                             : dryrun::PathKind::kCombined;
      const dryrun::ExperimentResult r = runner.run(sc, task, col.label, true, runner.seconds);
      paper.table1.conditions[c] = eval::evaluate_run(r.samples);
      report::Json j = report::Json::object();
      j.set("condition", col.key);
      j.set("wall_s", r.wall_s);
      j.set("evaluated_ticks", r.samples.size());
      runs.push(std::move(j));
    }
  }
  if (want("table2")) {
    for (std::size_t c = 0; c < eval::paper::kTable2Conditions; ++c) {
      const auto& col = eval::paper::kTable2Columns[c];
      const sim::Scenario sc = condition_scenario(base, 0.0, col.frequency_hz);
      dryrun::TaskSpec task;
      task.space = geo::Space::kScs;
      const dryrun::ExperimentResult r = runner.run(sc, task, col.label, false, runner.seconds);
      paper.table2.conditions[c] = eval::evaluate_point_tracking(r.samples, eval::Track::kRobot);
    }
  }
  if (want("fig12")) {
    const double still_min = base.object.r_min_m, still_max = base.object.r_max_m;
    const double fig_seconds = std::min(runner.seconds, 18.0);
    const double stiffness[2] = {300.0, 600.0};
    for (double kz : stiffness) {
      dryrun::TaskSpec task;
      task.offset_m = 0.01;
      task.ramp_rate_m_per_s = -0.005;
      task.ramp_delay_s = 2.0;
      task.ramp_min_m = -0.06;
      task.gains.k_translation_n_per_m.z() = kz;
      report::ForcePanel panel;
      char title[64];
      std::snprintf(title, sizeof title, "k_z = %.0f N/m", kz);
      panel.title = title;
      panel.still_rmin = runner.run(condition_scenario(base, still_min, 0.0), task, "Fig. 12", false, fig_seconds).force;
      panel.still_rmax = runner.run(condition_scenario(base, still_max, 0.0), task, "Fig. 12", false, fig_seconds).force;
      for (double f : {0.25, 0.5}) {
        panel.deforming.push_back(
            runner.run(condition_scenario(base, 0.0, f), task, "Fig. 12", false, fig_seconds).force);
        panel.deforming_labels.push_back(f == 0.25 ? "0.25 Hz" : "0.5 Hz");
        panel.results.push_back(eval::check_force_band(panel.still_rmin, panel.still_rmax,
                                                       panel.deforming.back(),
                                                       runner.controller.safety.contact_force_limit_n,
                                                       0.25));
        paper.goals.push_back(eval::paper::check_force_goal(
            panel.results.back(), (std::string(title) + " " + panel.deforming_labels.back()).c_str()));
      }
      paper.force.push_back(std::move(panel));
    }
    paper.force_limit_n = runner.controller.safety.contact_force_limit_n;
  }
  for (auto& g : eval::paper::check_table1_goals(paper.table1)) paper.goals.push_back(g);
  for (auto& g : eval::paper::check_table2_goals(paper.table2)) paper.goals.push_back(g);
  paper.notes_markdown =
      "Table III (a TEACH demonstration replayed) is not reproduced by `imp eval paper` yet: the "
      "simulator has no simulated human to guide the arm in TEACH mode.\n";

  report::PlotOptions po;
  po.enabled = plots;
  const report::ReportFiles files = report::write_paper_report(out_dir, paper, po);
  std::string text = "Table I (simulated [paper]):\n" + eval::paper::format_table1(paper.table1) +
                     "\nTable II (simulated [paper]):\n" + eval::paper::format_table2(paper.table2) +
                     "\nGoals (DESIGN.md section 9):\n" + eval::paper::format_goals(paper.goals) +
                     "\nTable III: not reproduced (see summary.md)\n";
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
  std::vector<std::string> parts;
  bool paper = false, json = false, plots = true;
  Runner runner;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value (see --help)");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (a == "paper" && i == 1) {
      paper = true;
    } else if (a == "--scenario") {
      scenario_file = value();
    } else if (a == "--task") {
      task_file = value();
    } else if (a == "--pipeline") {
      pipeline_file = value();
    } else if (a == "--out") {
      out_dir = value();
    } else if (a == "--seconds") {
      runner.seconds = parse_number(a, value(), 0.001, 3600.0);
    } else if (a == "--only") {
      std::string list = value();
      std::size_t start = 0;
      while (start <= list.size()) {
        const std::size_t comma = list.find(',', start);
        const std::string item = list.substr(start, comma - start);
        if (item != "table1" && item != "table2" && item != "fig12") {
          throw std::invalid_argument("--only: unknown part '" + item + "' (table1, table2, fig12)");
        }
        parts.push_back(item);
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else if (a == "--json") {
      json = true;
    } else if (a == "--no-plots") {
      plots = false;
    } else if (a == "--quiet") {
      runner.quiet = true;
    } else {
      throw std::invalid_argument("unknown option '" + a + "' (see imp eval --help)");
    }
  }
  runner.pipeline = host::load_pipeline_config(pipeline_file);
  if (paper) {
    if (!scenario_file.empty()) throw std::invalid_argument("paper and --scenario exclude each other");
    return run_paper(parts, runner, out_dir, json, plots);
  }
  if (scenario_file.empty()) {
    throw std::invalid_argument("say what to evaluate: imp eval paper, or --scenario FILE");
  }
  const sim::Scenario scenario = sim::load_scenario(scenario_file);
  const dryrun::TaskSpec task = task_file.empty() ? dryrun::TaskSpec{} : dryrun::load_task_spec(task_file);
  runner.total = 1;
  dryrun::ExperimentOptions options;
  options.duration_s = runner.seconds;
  const dryrun::ExperimentResult r = runner.run(scenario, task, "scenario", true, runner.seconds);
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
