// The report folder of an evaluated run (layout and keys: docs/results-format.md):
//   summary.md     the run's errors beside the paper's figures, the goals, links to the plots
//   samples.csv    one row per evaluated sample: ground truth, every track's pose and errors
//   frames.csv     one row per camera frame: the robot's occlusion fraction
//   results.json   the same figures, machine-readable
//   paths.png, errors.png, occlusion.png   from tools/report/plot_run.py (python3 +
//                  matplotlib; when missing the report says so and the rest is still written)
// and, for `imp eval paper`, the tables of the whole reproduction plus fig12.png
// (tools/report/plot_force.py). Throws std::runtime_error naming the path when a file cannot
// be written.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tools/eval/metrics.hpp"
#include "tools/eval/paper_tables.hpp"
#include "tools/report/json.hpp"

namespace imp::report {

/// Per camera frame.
struct FrameRecord {
  double t_s = 0.0;
  double occlusion_fraction = 0.0;  ///< share of the object's pixels hidden by the robot, [0, 1]
  /// The FEM tracker's radial RMS error [m] over the patch region's surface vertices it saw
  /// (data term) and did not see that frame; NaN (empty in frames.csv) when there were none.
  double patch_visible_rms_m = std::numeric_limits<double>::quiet_NaN();
  double patch_occluded_rms_m = std::numeric_limits<double>::quiet_NaN();
};

inline constexpr std::size_t kNoCondition = std::numeric_limits<std::size_t>::max();

struct RunReport {
  std::string title;     ///< e.g. "Dry run — default scenario"
  std::string scenario;  ///< scenario file or name, printed in the summary
  /// Column of the paper's Table I to compare with (kNoCondition: none).
  std::size_t paper_condition = kNoCondition;
  std::vector<eval::Sample> samples;
  std::vector<FrameRecord> frames;
  eval::MetricsOptions options;
  std::string notes_markdown;  ///< appended to summary.md as is
};

/// What was written, and whether the plots could be made.
struct ReportFiles {
  std::string dir;
  std::vector<std::string> files;  ///< every file written, plots included
  bool plots_made = false;
  std::string plot_message;  ///< why the plots are missing (empty when made)
};

/// Options of the plot step.
struct PlotOptions {
  bool enabled = true;
  /// Interpreter to use; empty: $IMP_PYTHON, then `python3`, then /usr/bin/python3, the first
  /// that can import matplotlib.
  std::string python;
};

/// Writes a run's report folder (created with its parents).
ReportFiles write_run_report(const std::string& dir, const RunReport& run,
                             const eval::RunMetrics& metrics,
                             const std::vector<eval::paper::GoalCheck>& goals,
                             const PlotOptions& plots = {});

/// The paper reproduction (`imp eval paper`): the measured tables, the force runs of Fig. 12.
struct ForcePanel {
  std::string title;  ///< e.g. "k = 1"
  std::vector<eval::ForceSample> still_rmin, still_rmax;
  std::vector<std::vector<eval::ForceSample>> deforming;  ///< one per deformation rate
  std::vector<std::string> deforming_labels;              ///< e.g. "0.25Hz"
  std::vector<eval::ForceBandResult> results;             ///< one per deforming run
};
struct PaperReport {
  eval::paper::Table1Measured table1;
  eval::paper::Table2Measured table2;
  eval::paper::Table3Measured table3;
  std::vector<ForcePanel> force;
  double force_limit_n = 0.0;
  std::vector<eval::paper::GoalCheck> goals;
  std::string notes_markdown;
};
ReportFiles write_paper_report(const std::string& dir, const PaperReport& paper,
                               const PlotOptions& plots = {});

// ---- the pieces (used by the writers above; public for tests and other tools) ----------------

void write_samples_csv(const std::string& path, std::span<const eval::Sample> samples,
                       const eval::MetricsOptions& options);
void write_frames_csv(const std::string& path, std::span<const FrameRecord> frames);
void write_force_csv(const std::string& path, std::span<const eval::ForceSample> samples);
void write_text_file(const std::string& path, const std::string& text);

[[nodiscard]] Json stats_json(const eval::ErrorStats& s, double scale);
/// {"IMP": {"r_cm": {...}, "theta_1e-2rad": ..., "phi_1e-2rad": ..., "alpha_1e-2rad": ...}, ...}
[[nodiscard]] Json metrics_json(const eval::RunMetrics& m);
[[nodiscard]] Json goals_json(const std::vector<eval::paper::GoalCheck>& goals);

/// Finds an interpreter that can import matplotlib; empty when none. `tried` lists what was
/// tried, for the message.
[[nodiscard]] std::string find_python_with_matplotlib(const PlotOptions& options,
                                                      std::string& tried);
/// tools/report/<name>: $IMP_REPORT_SCRIPTS/<name> if set, else the source tree's copy.
[[nodiscard]] std::string script_path(const std::string& name);
/// Runs `python script args...`, its output to `log_path`; returns its exit status (−1: could
/// not start).
int run_script(const std::string& python, const std::string& script,
               const std::vector<std::string>& args, const std::string& log_path);

}  // namespace imp::report
