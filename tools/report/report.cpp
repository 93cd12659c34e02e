#include "tools/report/report.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace imp::report {
namespace fs = std::filesystem;
namespace {

#ifndef IMP_REPORT_SCRIPT_DIR
#define IMP_REPORT_SCRIPT_DIR "tools/report"
#endif

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

void make_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw std::runtime_error("cannot create report folder " + dir + ": " + ec.message());
  }
}

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + path);
  return f;
}

void close_checked(std::ofstream& f, const std::string& path) {
  f.flush();
  if (!f) throw std::runtime_error("write failed: " + path);
}

/// A CSV number: shortest form that reads back within 1e-9 relative; empty for non-finite.
std::string n(double v) { return std::isfinite(v) ? fmt("%.10g", v) : std::string(); }

const char* space_name(eval::Space s) { return s == eval::Space::kScs ? "SCS" : "DCS"; }

const char* rejection_name(eval::Rejection r) {
  switch (r) {
    case eval::Rejection::kNone:
      return "";
    case eval::Rejection::kNonFinite:
      return "non_finite";
    case eval::Rejection::kBadRadius:
      return "bad_radius";
    case eval::Rejection::kMissingMaterialPoint:
      return "missing_material_point";
  }
  return "?";
}

constexpr std::array<eval::Track, eval::kTrackCount> kTracks = {
    eval::Track::kImp, eval::Track::kDvp, eval::Track::kDvpo, eval::Track::kRobot};

/// Runs one plot script if an interpreter is there; records what happened.
void plot(const PlotOptions& options, const std::string& script,
          const std::vector<std::string>& args, const std::string& log_path,
          const std::vector<std::string>& expected, ReportFiles& files) {
  if (!options.enabled) {
    files.plot_message = "plots disabled";
    return;
  }
  std::string tried;
  const std::string python = find_python_with_matplotlib(options, tried);
  if (python.empty()) {
    files.plot_message = "no PNG plots: no python3 with matplotlib found (tried " + tried +
                         "); install it with `apt-get install python3-matplotlib` (or set "
                         "IMP_PYTHON) — the CSV logs are written";
    return;
  }
  const std::string path = script_path(script);
  const int rc = run_script(python, path, args, log_path);
  files.files.push_back(log_path);
  if (rc != 0) {
    files.plot_message = fmt("no PNG plots: %s exited with status %d (its output: %s)",
                             path.c_str(), rc, log_path.c_str());
    return;
  }
  for (const std::string& png : expected) {
    if (fs::exists(png)) files.files.push_back(png);
  }
  files.plots_made = true;
}

}  // namespace

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f = open_out(path);
  f << text;
  close_checked(f, path);
}

void write_samples_csv(const std::string& path, std::span<const eval::Sample> samples,
                       const eval::MetricsOptions& options) {
  std::ofstream f = open_out(path);
  f << "t_s,space,radius_m,centre_x,centre_y,centre_z,u_m,v_m,offset_m,material_x,material_y,"
       "material_z,true_x,true_y,true_z,true_r_m,true_theta_rad,true_phi_rad,phi_counted,"
       "rejection";
  for (eval::Track t : kTracks) {
    const char* k = eval::track_name(t);
    f << fmt(",%s_tip_x,%s_tip_y,%s_tip_z,%s_axis_x,%s_axis_y,%s_axis_z,%s_err_r_m,"
             "%s_err_theta_rad,%s_err_phi_rad,%s_err_angle_rad",
             k, k, k, k, k, k, k, k, k, k);
  }
  f << '\n';
  const std::vector<eval::SampleErrors> errors = eval::per_sample_errors(samples, options);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const eval::Sample& s = samples[i];
    const eval::SampleErrors& e = errors[i];
    const bool ok = e.rejection == eval::Rejection::kNone;
    f << n(s.t_s) << ',' << space_name(s.space) << ',' << n(s.radius_m) << ','
      << n(s.centre_m.x()) << ',' << n(s.centre_m.y()) << ',' << n(s.centre_m.z()) << ','
      << n(s.uv_m.x()) << ',' << n(s.uv_m.y()) << ',' << n(s.offset_m) << ',';
    if (s.material_point_m) {
      f << n(s.material_point_m->x()) << ',' << n(s.material_point_m->y()) << ','
        << n(s.material_point_m->z()) << ',';
    } else {
      f << ",,,";
    }
    if (ok) {
      f << n(e.truth.point_m.x()) << ',' << n(e.truth.point_m.y()) << ','
        << n(e.truth.point_m.z()) << ',' << n(e.truth.target.r) << ','
        << n(e.truth.target.theta) << ',' << n(e.truth.target.phi) << ','
        << (e.truth.phi_counted ? 1 : 0) << ',';
    } else {
      f << ",,,,,,,";
    }
    f << rejection_name(e.rejection);
    for (std::size_t k = 0; k < eval::kTrackCount; ++k) {
      if (s.poses[k]) {
        const eval::ToolPose& p = *s.poses[k];
        f << ',' << n(p.tip_m.x()) << ',' << n(p.tip_m.y()) << ',' << n(p.tip_m.z()) << ','
          << n(p.axis.x()) << ',' << n(p.axis.y()) << ',' << n(p.axis.z());
      } else {
        f << ",,,,,,";
      }
      if (e.errors[k]) {
        const eval::PoseErrors& pe = *e.errors[k];
        f << ',' << n(pe.r_m) << ',' << n(pe.theta_rad) << ','
          << (pe.phi_counted ? n(pe.phi_rad) : std::string()) << ',' << n(pe.angle_rad);
      } else {
        f << ",,,,";
      }
    }
    f << '\n';
  }
  close_checked(f, path);
}

void write_frames_csv(const std::string& path, std::span<const FrameRecord> frames) {
  std::ofstream f = open_out(path);
  f << "t_s,occlusion_fraction,patch_visible_rms_m,patch_occluded_rms_m\n";
  for (const FrameRecord& r : frames)
    f << n(r.t_s) << ',' << n(r.occlusion_fraction) << ',' << n(r.patch_visible_rms_m) << ','
      << n(r.patch_occluded_rms_m) << '\n';
  close_checked(f, path);
}

void write_force_csv(const std::string& path, std::span<const eval::ForceSample> samples) {
  std::ofstream f = open_out(path);
  f << "t_s,offset_m,force_n,in_contact\n";
  for (const eval::ForceSample& s : samples) {
    f << n(s.t_s) << ',' << n(s.offset_m) << ',' << n(s.force_n) << ',' << (s.in_contact ? 1 : 0)
      << '\n';
  }
  close_checked(f, path);
}

Json stats_json(const eval::ErrorStats& s, double scale) {
  Json j = Json::object();
  j.set("rmse", s.count ? Json(s.rmse * scale) : Json());
  j.set("mean", s.count ? Json(s.mean * scale) : Json());
  j.set("std", s.count ? Json(s.std * scale) : Json());
  j.set("count", s.count);
  return j;
}

Json metrics_json(const eval::RunMetrics& m) {
  Json j = Json::object();
  j.set("samples", m.samples);
  Json rej = Json::object();
  rej.set("non_finite", m.rejected_non_finite);
  rej.set("bad_radius", m.rejected_bad_radius);
  rej.set("missing_material_point", m.rejected_missing_material_point);
  j.set("rejected", rej);
  j.set("phi_skipped_near_pole", m.phi_skipped_near_pole);
  Json tracks = Json::object();
  for (eval::Track t : kTracks) {
    const eval::TrackMetrics& tm = m.track(t);
    if (tm.empty() && tm.invalid_poses == 0) continue;
    Json o = Json::object();
    o.set("r_cm", stats_json(tm.r_m, 100.0));
    o.set("theta_1e-2rad", stats_json(tm.theta_rad, 100.0));
    o.set("phi_1e-2rad", stats_json(tm.phi_rad, 100.0));
    o.set(t == eval::Track::kRobot ? "beta_1e-2rad" : "alpha_1e-2rad",
          stats_json(tm.angle_rad, 100.0));
    o.set("invalid_poses", tm.invalid_poses);
    tracks.set(eval::track_name(t), o);
  }
  j.set("tracks", tracks);
  return j;
}

Json goals_json(const std::vector<eval::paper::GoalCheck>& goals) {
  Json a = Json::array();
  for (const auto& g : goals) {
    Json o = Json::object();
    o.set("name", g.name);
    o.set("measured", g.measured_present ? Json(g.measured) : Json());
    o.set("limit", g.limit);
    o.set("at_least", g.at_least);
    o.set("passed", g.passed());
    a.push(o);
  }
  return a;
}

std::string script_path(const std::string& name) {
  if (const char* dir = std::getenv("IMP_REPORT_SCRIPTS"); dir && *dir) {
    return std::string(dir) + "/" + name;
  }
  return std::string(IMP_REPORT_SCRIPT_DIR) + "/" + name;
}

int run_script(const std::string& python, const std::string& script,
               const std::vector<std::string>& args, const std::string& log_path) {
  std::vector<std::string> argv_s = {python, script};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    const int fd = log_path.empty() ? open("/dev/null", O_WRONLY)
                                    : open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execvp(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return -1;
}

std::string find_python_with_matplotlib(const PlotOptions& options, std::string& tried) {
  std::vector<std::string> candidates;
  if (!options.python.empty()) {
    candidates.push_back(options.python);
  } else {
    if (const char* env = std::getenv("IMP_PYTHON"); env && *env) candidates.emplace_back(env);
    candidates.emplace_back("python3");
    candidates.emplace_back("/usr/bin/python3");
  }
  tried.clear();
  for (const std::string& py : candidates) {
    if (!tried.empty()) tried += ", ";
    tried += py;
    std::vector<std::string> argv_s = {py, "-c", "import matplotlib"};
    std::vector<char*> argv;
    for (std::string& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid < 0) continue;
    if (pid == 0) {
      const int fd = open("/dev/null", O_WRONLY);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
      execvp(argv[0], argv.data());
      _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return py;
  }
  return {};
}

ReportFiles write_run_report(const std::string& dir, const RunReport& run,
                             const eval::RunMetrics& metrics,
                             const std::vector<eval::paper::GoalCheck>& goals,
                             const PlotOptions& plots) {
  make_dir(dir);
  ReportFiles files;
  files.dir = dir;
  const std::string samples_csv = dir + "/samples.csv";
  const std::string frames_csv = dir + "/frames.csv";
  write_samples_csv(samples_csv, run.samples, run.options);
  files.files.push_back(samples_csv);
  write_frames_csv(frames_csv, run.frames);
  files.files.push_back(frames_csv);

  std::vector<std::string> args = {"--samples", samples_csv, "--out", dir, "--title", run.title};
  if (!run.frames.empty()) {
    args.push_back("--frames");
    args.push_back(frames_csv);
  }
  std::vector<std::string> pngs = {dir + "/paths.png", dir + "/errors.png"};
  if (!run.frames.empty()) pngs.push_back(dir + "/occlusion.png");
  plot(plots, "plot_run.py", args, dir + "/plots.log", pngs, files);

  const bool with_paper = run.paper_condition < eval::paper::kTable1Conditions;
  std::string md = "# " + (run.title.empty() ? std::string("Evaluation") : run.title) + "\n\n";
  if (!run.scenario.empty()) md += "Scenario: `" + run.scenario + "`\n\n";
  md += fmt("Units: r in cm; θ, φ, α, β in 10⁻² rad. φ is not counted where θ* < %.3g rad "
            "(near the pole).\n\n",
            run.options.min_theta_for_phi_rad);
  md += eval::paper::format_run(metrics, run.paper_condition) + "\n";
  if (with_paper) {
    eval::paper::Table1Measured t;
    t.conditions[run.paper_condition] = metrics;
    md += eval::paper::format_table1(t) + "\n";
  }
  if (!goals.empty()) md += "## Goals (DESIGN.md §9)\n\n" + eval::paper::format_goals(goals) + "\n";
  md += "## Plots\n\n";
  if (files.plots_made) {
    md += "![paths](paths.png)\n\n![errors](errors.png)\n\n";
    if (!run.frames.empty()) md += "![occlusion](occlusion.png)\n\n";
  } else {
    md += files.plot_message + "\n\n";
  }
  if (!run.notes_markdown.empty()) md += run.notes_markdown + "\n";
  write_text_file(dir + "/summary.md", md);
  files.files.push_back(dir + "/summary.md");

  Json j = Json::object();
  j.set("schema", "imp-results/1");
  j.set("kind", "run");
  j.set("title", run.title);
  j.set("scenario", run.scenario);
  j.set("paper_condition",
        with_paper ? Json(eval::paper::kTable1Columns[run.paper_condition].key) : Json());
  j.set("min_theta_for_phi_rad", run.options.min_theta_for_phi_rad);
  j.set("metrics", metrics_json(metrics));
  j.set("goals", goals_json(goals));
  std::size_t met = 0;
  for (const auto& g : goals) met += g.passed() ? 1 : 0;
  j.set("goals_met", met);
  j.set("goals_total", goals.size());
  j.set("plots", files.plots_made ? Json("made") : Json(files.plot_message));
  write_text_file(dir + "/results.json", j.dump());
  files.files.push_back(dir + "/results.json");
  return files;
}

ReportFiles write_paper_report(const std::string& dir, const PaperReport& paper,
                               const PlotOptions& plots) {
  make_dir(dir);
  ReportFiles files;
  files.dir = dir;

  // Fig. 12: CSVs, then one plot with a panel per gain level.
  std::vector<std::string> args = {"--out", dir + "/fig12.png"};
  if (paper.force_limit_n > 0.0) {
    args.push_back("--limit");
    args.push_back(fmt("%.6g", paper.force_limit_n));
  }
  Json force_json = Json::array();
  for (std::size_t p = 0; p < paper.force.size(); ++p) {
    const ForcePanel& panel = paper.force[p];
    const std::string base = dir + fmt("/force_panel%zu", p);
    write_force_csv(base + "_still_rmin.csv", panel.still_rmin);
    write_force_csv(base + "_still_rmax.csv", panel.still_rmax);
    files.files.push_back(base + "_still_rmin.csv");
    files.files.push_back(base + "_still_rmax.csv");
    args.push_back("--panel");
    args.push_back(panel.title);
    args.push_back(base + "_still_rmin.csv");
    args.push_back(base + "_still_rmax.csv");
    Json pj = Json::object();
    pj.set("title", panel.title);
    Json runs = Json::array();
    for (std::size_t d = 0; d < panel.deforming.size(); ++d) {
      const std::string label =
          d < panel.deforming_labels.size() ? panel.deforming_labels[d] : fmt("run%zu", d);
      const std::string path = base + "_deforming_" + label + ".csv";
      write_force_csv(path, panel.deforming[d]);
      files.files.push_back(path);
      args.push_back(path);
      Json rj = Json::object();
      rj.set("label", label);
      if (d < panel.results.size()) {
        const eval::ForceBandResult& r = panel.results[d];
        rj.set("samples_checked", r.samples_checked);
        rj.set("outside_band", r.outside_band);
        rj.set("max_excess_n", r.max_excess_n);
        rj.set("contact_lost_after_made", r.contact_lost_after_made);
        rj.set("approach_breaks", r.approach_breaks);
        rj.set("first_contact_t_s", r.first_contact_t_s >= 0 ? Json(r.first_contact_t_s) : Json());
        rj.set("max_force_n", r.max_force_n);
        rj.set("above_limit", r.above_limit);
        rj.set("passed", r.passed());
      }
      runs.push(rj);
    }
    if (panel.deforming.empty()) args.push_back(base + "_still_rmax.csv");  // script needs 3
    pj.set("deforming", runs);
    force_json.push(pj);
  }
  if (!paper.force.empty()) {
    plot(plots, "plot_force.py", args, dir + "/plots.log", {dir + "/fig12.png"}, files);
  } else {
    files.plot_message = "no force runs";
  }

  std::string md = "# The paper's experiments, reproduced in simulation\n\n"
                   "Each cell: simulated [paper]. Units: r in cm; θ, φ, α, β in 10⁻² rad.\n\n";
  md += eval::paper::format_table1(paper.table1) + "\n";
  md += eval::paper::format_table2(paper.table2) + "\n";
  md += eval::paper::format_table3(paper.table3) + "\n";
  md += "## Fig. 12 — contact force\n\n";
  for (const ForcePanel& panel : paper.force) {
    for (std::size_t d = 0; d < panel.results.size(); ++d) {
      const eval::ForceBandResult& r = panel.results[d];
      const std::string breaks =
          r.approach_breaks == 0
              ? std::string()
              : fmt(" (broken %zu times while grazing at offset ≥ 0)", r.approach_breaks);
      md += fmt("- %s, %s: %s — %zu of %zu in-contact samples outside the still band (max "
                "excess %.2f N), contact %s%s, max force %.2f N%s\n",
                panel.title.c_str(),
                d < panel.deforming_labels.size() ? panel.deforming_labels[d].c_str() : "?",
                r.passed() ? "PASS" : "FAIL", r.outside_band, r.samples_checked, r.max_excess_n,
                r.contact_lost_after_made ? "LOST while pressing" : "kept while pressing",
                breaks.c_str(), r.max_force_n, r.above_limit ? " (ABOVE the limit)" : "");
    }
  }
  md += files.plots_made ? "\n![Fig. 12](fig12.png)\n\n" : "\n" + files.plot_message + "\n\n";
  md += "## Goals (DESIGN.md §9)\n\n" + eval::paper::format_goals(paper.goals) + "\n";
  if (!paper.notes_markdown.empty()) md += paper.notes_markdown + "\n";
  write_text_file(dir + "/summary.md", md);
  files.files.push_back(dir + "/summary.md");

  Json j = Json::object();
  j.set("schema", "imp-results/1");
  j.set("kind", "paper");
  Json t1 = Json::object();
  for (std::size_t c = 0; c < eval::paper::kTable1Conditions; ++c) {
    if (paper.table1.conditions[c]) {
      t1.set(eval::paper::kTable1Columns[c].key, metrics_json(*paper.table1.conditions[c]));
    }
  }
  j.set("table1", t1);
  Json t2 = Json::object();
  for (std::size_t c = 0; c < eval::paper::kTable2Conditions; ++c) {
    if (!paper.table2.conditions[c]) continue;
    Json o = Json::object();
    const char* axes[3] = {"x_cm", "y_cm", "z_cm"};
    for (std::size_t a = 0; a < 3; ++a) {
      o.set(axes[a], stats_json(paper.table2.conditions[c]->axis_m[a], 100.0));
    }
    o.set("samples", paper.table2.conditions[c]->samples);
    t2.set(eval::paper::kTable2Columns[c].key, o);
  }
  j.set("table2", t2);
  Json t3 = Json::object();
  for (std::size_t c = 0; c < eval::paper::kTable3Conditions; ++c) {
    if (paper.table3.conditions[c]) {
      t3.set(eval::paper::kTable3Columns[c].key, metrics_json(*paper.table3.conditions[c]));
    }
  }
  j.set("table3", t3);
  j.set("fig12", force_json);
  j.set("force_limit_n", paper.force_limit_n);
  j.set("goals", goals_json(paper.goals));
  std::size_t met = 0;
  for (const auto& g : paper.goals) met += g.passed() ? 1 : 0;
  j.set("goals_met", met);
  j.set("goals_total", paper.goals.size());
  j.set("plots", files.plots_made ? Json("made") : Json(files.plot_message));
  write_text_file(dir + "/results.json", j.dump());
  files.files.push_back(dir + "/results.json");
  return files;
}

}  // namespace imp::report
