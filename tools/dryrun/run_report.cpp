#include "tools/dryrun/run_report.hpp"

#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "shared/config/config.hpp"

namespace imp::dryrun {

namespace {

std::string format_timing(const char* name, const TimingSummary& t) {
  char line[160];
  std::snprintf(line, sizeof line, "  %-22s median %7.2f ms   p99 %7.2f ms   max %7.2f ms  (n=%zu)\n",
                name, 1e3 * t.median_s, 1e3 * t.p99_s, 1e3 * t.max_s, t.count);
  return line;
}

report::Json timing_json(const TimingSummary& t) {
  report::Json j = report::Json::object();
  j.set("count", t.count);
  j.set("median_ms", 1e3 * t.median_s);
  j.set("p99_ms", 1e3 * t.p99_s);
  j.set("max_ms", 1e3 * t.max_s);
  return j;
}

}  // namespace

control::ControllerConfig load_controller_config(const std::string& file) {
  control::ControllerConfig c;
  config::load_file(file, [&](config::Section& s) {
    s.table("controller", [&](config::Section& t) { control::bind(t, c); }, "the controller");
  });
  if (const std::string why = control::validate(c); !why.empty()) {
    throw std::invalid_argument(file + ": " + why);
  }
  return c;
}

EvaluatedRun evaluate(const sim::Scenario& scenario, const TaskSpec& task,
                      const ExperimentOptions& options, const ExperimentResult& r) {
  EvaluatedRun run;
  run.metrics = eval::evaluate_run(r.samples);
  run.condition = paper_condition(scenario, task);
  if (run.condition != report::kNoCondition) {
    eval::paper::Table1Measured measured;
    measured.conditions[run.condition] = run.metrics;
    run.goals = eval::paper::check_table1_goals(measured);
  }

  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line,
                "%s: %.1f s simulated in %.1f s wall (%.2fx real time), %zu evaluated ticks\n",
                r.scenario_name.c_str(), r.simulated_s, r.wall_s,
                r.wall_s > 0 ? r.simulated_s / r.wall_s : 0.0, r.samples.size());
  out << line;
  std::snprintf(line, sizeof line,
                "modes (ticks): WAIT_TOPOLOGY %zu  TRACKING %zu  STALE %zu  HOLD %zu  TEACH %zu  "
                "FAULT %zu\n",
                r.ticks_by_mode[0], r.ticks_by_mode[1], r.ticks_by_mode[2], r.ticks_by_mode[3],
                r.ticks_by_mode[4], r.ticks_by_mode[5]);
  out << line;
  std::snprintf(line, sizeof line,
                "host: %llu frames, %llu snapshots, %llu segmentation lost, %llu tracking lost; "
                "patch visible %.0f%% on average; modelled capture->use latency %.0f ms; "
                "%llu cloud points dropped near the tool\n",
                static_cast<unsigned long long>(r.pipeline.frames),
                static_cast<unsigned long long>(r.pipeline.snapshots),
                static_cast<unsigned long long>(r.pipeline.segmentation_lost),
                static_cast<unsigned long long>(r.pipeline.tracking_lost),
                100.0 * r.mean_visible_fraction, 1e3 * options.host_latency_s,
                static_cast<unsigned long long>(r.pipeline.points_near_tool));
  out << line;
  const eval::ErrorStats& tv = r.tracking_error_visible_m;
  const eval::ErrorStats& to = r.tracking_error_occluded_m;
  std::snprintf(line, sizeof line,
                "FEM tracking, dome vertices against the true sphere (|p-c| - R): visible RMSE "
                "%.2f mm (mean %+.2f, n %zu), occluded RMSE %.2f mm (mean %+.2f, n %zu)\n",
                1e3 * tv.rmse, 1e3 * tv.mean, tv.count, 1e3 * to.rmse, 1e3 * to.mean, to.count);
  out << line;
  std::snprintf(line, sizeof line,
                "  patch region (within 0.35 rad of the pole), worst frame after 1 s: visible RMS "
                "%.2f mm (%zu of %zu frames above %.1f), occluded RMS %.2f mm (%zu of %zu above "
                "%.1f)\n",
                1e3 * r.patch_visible_worst_frame_rms_m, r.patch_frames_visible_over,
                r.patch_frames_with_visible, 1e3 * kPatchVisibleGoalM,
                1e3 * r.patch_occluded_worst_frame_rms_m, r.patch_frames_occluded_over,
                r.patch_frames_with_occluded, 1e3 * kPatchOccludedGoalM);
  out << line;
  std::snprintf(line, sizeof line,
                "  DCS orientation against the SCS (best-fit turn about the seed), worst frame "
                "after 1 s: %.3f deg\n",
                r.dcs_rotation_worst_rad * 180.0 / std::numbers::pi);
  out << line;
  out << "timing (this machine, wall clock):\n"
      << format_timing("host pipeline/frame", r.pipeline_time)
      << format_timing("  segmentation", r.segmentation_time)
      << format_timing("  FEM tracking", r.tracking_time)
      << format_timing("target tick compute", r.tick_compute);
  std::snprintf(line, sizeof line,
                "max contact force %.2f N; snapshots rejected by target %llu; path points off the "
                "patch (clamped onto its rim) %llu ticks\n\n",
                r.max_contact_force_n,
                static_cast<unsigned long long>(r.producer.snapshots_rejected),
                static_cast<unsigned long long>(r.ticks.planner_outside));
  out << line;
  out << "Table I metrics of this run (RMSE; r in cm, angles in 1e-2 rad) beside the paper:\n"
      << eval::paper::format_run(run.metrics, run.condition);
  if (!run.goals.empty()) out << "\nDESIGN.md section 9 goals:\n" << eval::paper::format_goals(run.goals);
  run.text = out.str();

  report::Json j = report::Json::object();
  j.set("scenario", r.scenario_name);
  j.set("simulated_s", r.simulated_s);
  j.set("wall_s", r.wall_s);
  j.set("evaluated_ticks", r.samples.size());
  if (run.condition != report::kNoCondition) {
    j.set("paper_condition", eval::paper::kTable1Columns[run.condition].key);
  }
  j.set("metrics", report::metrics_json(run.metrics));
  j.set("goals", report::goals_json(run.goals));
  report::Json host = report::Json::object();
  host.set("frames", r.pipeline.frames);
  host.set("snapshots", r.pipeline.snapshots);
  host.set("segmentation_lost", r.pipeline.segmentation_lost);
  host.set("tracking_lost", r.pipeline.tracking_lost);
  host.set("frames_with_tool", r.pipeline.frames_with_tool);
  host.set("points_near_tool", r.pipeline.points_near_tool);
  host.set("mean_visible_fraction", r.mean_visible_fraction);
  host.set("tracking_error_visible_mm", report::stats_json(r.tracking_error_visible_m, 1e3));
  host.set("tracking_error_occluded_mm", report::stats_json(r.tracking_error_occluded_m, 1e3));
  host.set("patch_visible_worst_frame_rms_mm", 1e3 * r.patch_visible_worst_frame_rms_m);
  host.set("patch_occluded_worst_frame_rms_mm", 1e3 * r.patch_occluded_worst_frame_rms_m);
  host.set("patch_frames_with_occluded", r.patch_frames_with_occluded);
  host.set("patch_frames_with_visible", r.patch_frames_with_visible);
  host.set("patch_frames_visible_over_goal", r.patch_frames_visible_over);
  host.set("patch_frames_occluded_over_goal", r.patch_frames_occluded_over);
  host.set("dcs_rotation_worst_deg", r.dcs_rotation_worst_rad * 180.0 / std::numbers::pi);
  host.set("modelled_latency_ms", 1e3 * options.host_latency_s);
  host.set("pipeline_time", timing_json(r.pipeline_time));
  host.set("segmentation_time", timing_json(r.segmentation_time));
  host.set("tracking_time", timing_json(r.tracking_time));
  j.set("host", host);
  report::Json target = report::Json::object();
  const char* names[] = {"wait_topology", "tracking", "stale", "hold", "teach", "fault"};
  report::Json modes = report::Json::object();
  for (int i = 0; i < 6; ++i) modes.set(names[i], r.ticks_by_mode[i]);
  target.set("ticks_by_mode", modes);
  target.set("tick_compute", timing_json(r.tick_compute));
  target.set("snapshots_accepted", r.producer.snapshots_accepted);
  target.set("snapshots_rejected", r.producer.snapshots_rejected);
  target.set("contact_force_limits", r.ticks.contact_force_limits);
  target.set("torque_limits", r.ticks.torque_limits);
  target.set("planner_outside", r.ticks.planner_outside);
  target.set("workspace_clamps", r.ticks.workspace_clamps);
  target.set("max_contact_force_n", r.max_contact_force_n);
  j.set("target", target);
  run.json = std::move(j);
  return run;
}

report::ReportFiles write_report(const std::string& dir, const std::string& title,
                                 const sim::Scenario& scenario, const ExperimentResult& result,
                                 const EvaluatedRun& run, bool plots) {
  report::RunReport rr;
  rr.title = title;
  rr.scenario = scenario.name;
  rr.paper_condition = run.condition;
  rr.samples = result.samples;
  rr.frames = result.frames;
  rr.notes_markdown = "## Run\n\n```\n" + run.text + "```\n";
  report::PlotOptions po;
  po.enabled = plots;
  return report::write_run_report(dir, rr, run.metrics, run.goals, po);
}

}  // namespace imp::dryrun
