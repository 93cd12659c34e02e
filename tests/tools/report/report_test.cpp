// The report folder: files, CSV rows, results.json keys, and the plots when matplotlib is there.
#include "tools/report/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace imp::report {
namespace {
namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string temp_dir(const char* name) {
  const fs::path p = fs::temp_directory_path() / (std::string("imp_report_test_") + name + "_" +
                                                  std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

/// A circle at geodesic 2.5 cm, offset 3 cm, the planned pose 1 mm high, the robot 5 mm high.
RunReport circle_run() {
  RunReport r;
  r.title = "unit test run";
  r.scenario = "synthetic";
  r.paper_condition = 0;
  const Eigen::Vector3d c(0.26, 0.025, 0.08);
  for (int i = 0; i < 200; ++i) {
    eval::Sample s;
    s.t_s = i * 0.005;
    s.radius_m = 0.1;
    s.centre_m = c;
    const double phi = 2 * M_PI * i / 200.0;
    s.uv_m = 0.025 * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    s.offset_m = 0.03;
    const double th = 0.25;
    const Eigen::Vector3d dir(std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi),
                              std::cos(th));
    s.poses[0] = eval::ToolPose{c + 0.131 * dir, -dir};
    s.poses[3] = eval::ToolPose{c + 0.135 * dir, -dir};
    r.samples.push_back(s);
  }
  for (int f = 0; f < 30; ++f) r.frames.push_back({f / 30.0, 0.1 + 0.01 * f});
  r.frames[0].patch_visible_rms_m = 4e-4;  // and no occluded vertices: an empty field
  return r;
}

TEST(Report, WritesSummaryCsvAndJson) {
  const std::string dir = temp_dir("run");
  const RunReport run = circle_run();
  const eval::RunMetrics m = eval::evaluate_run(run.samples);
  eval::paper::Table1Measured t;
  t.conditions[0] = m;
  PlotOptions no_plots;
  no_plots.enabled = false;
  const ReportFiles files =
      write_run_report(dir, run, m, eval::paper::check_table1_goals(t), no_plots);
  EXPECT_FALSE(files.plots_made);

  const std::string csv = slurp(dir + "/samples.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 201);
  EXPECT_EQ(csv.rfind("t_s,space,radius_m,", 0), 0u);
  EXPECT_NE(csv.find("IMP_err_r_m"), std::string::npos);
  const std::string frames = slurp(dir + "/frames.csv");
  EXPECT_EQ(std::count(frames.begin(), frames.end(), '\n'), 31);
  EXPECT_EQ(frames.rfind("t_s,occlusion_fraction,patch_visible_rms_m,patch_occluded_rms_m\n"
                        "0,0.1,0.0004,\n0.03333333333,0.11,,\n",
                        0),
            0u)
      << frames.substr(0, 120);

  const Json j = Json::parse(slurp(dir + "/results.json"));
  EXPECT_EQ(j.find("schema")->as_string(), "imp-results/1");
  EXPECT_EQ(j.find("paper_condition")->as_string(), "still_circle_r10");
  const Json* imp = j.find("metrics")->find("tracks")->find("IMP");
  ASSERT_NE(imp, nullptr);
  EXPECT_NEAR(imp->find("r_cm")->find("rmse")->as_number(), 0.1, 1e-9);
  EXPECT_NEAR(j.find("metrics")->find("tracks")->find("Robot")->find("r_cm")->find("mean")
                  ->as_number(),
              0.5, 1e-9);
  EXPECT_EQ(j.find("metrics")->find("tracks")->find("DVP"), nullptr);
  EXPECT_GT(j.find("goals_total")->as_number(), 10);

  const std::string md = slurp(dir + "/summary.md");
  EXPECT_NE(md.find("# unit test run"), std::string::npos);
  EXPECT_NE(md.find("0.100 [0.3]"), std::string::npos) << md;
  EXPECT_NE(md.find("plots disabled"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Report, SaysClearlyWhenMatplotlibIsMissing) {
  const std::string dir = temp_dir("nopy");
  const RunReport run = circle_run();
  PlotOptions p;
  p.python = "/nonexistent/python3";
  const ReportFiles files = write_run_report(dir, run, eval::evaluate_run(run.samples), {}, p);
  EXPECT_FALSE(files.plots_made);
  EXPECT_NE(files.plot_message.find("apt-get install python3-matplotlib"), std::string::npos);
  EXPECT_NE(slurp(dir + "/summary.md").find("python3-matplotlib"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Report, UnwritableFolderThrowsNamingThePath) {
  const RunReport run = circle_run();
  PlotOptions p;
  p.enabled = false;
  try {
    (void)write_run_report("/proc/imp_no_such_dir/x", run, {}, {}, p);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/imp_no_such_dir/x"), std::string::npos);
  }
}

TEST(Report, MakesThePlotsWithMatplotlib) {
  std::string tried;
  if (find_python_with_matplotlib({}, tried).empty()) {
    GTEST_SKIP() << "no python3 with matplotlib (tried " << tried << ")";
  }
  const std::string dir = temp_dir("plots");
  const RunReport run = circle_run();
  const ReportFiles files = write_run_report(dir, run, eval::evaluate_run(run.samples), {});
  ASSERT_TRUE(files.plots_made) << files.plot_message << "\n" << slurp(dir + "/plots.log");
  for (const char* png : {"paths.png", "errors.png", "occlusion.png"}) {
    EXPECT_GT(fs::file_size(dir + "/" + png), 10000u) << png;
  }

  // Fig. 12 from synthetic force ramps.
  PaperReport paper;
  paper.table1.conditions[0] = eval::evaluate_run(run.samples);
  ForcePanel panel;
  panel.title = "k = 1";
  for (int i = 0; i <= 100; ++i) {
    const double d = 0.01 - 0.07 * i / 100.0;
    const bool c = d < 0;
    panel.still_rmin.push_back({i * 0.1, d, c ? -80 * d : 0.0, c});
    panel.still_rmax.push_back({i * 0.1, d, c ? -120 * d : 0.0, c});
  }
  panel.deforming.push_back(panel.still_rmin);
  panel.deforming_labels.push_back("0.5Hz");
  panel.results.push_back(eval::check_force_band(panel.still_rmin, panel.still_rmax,
                                                 panel.deforming[0], 20.0, 0.1));
  paper.force.push_back(panel);
  paper.force_limit_n = 20.0;
  const ReportFiles pf = write_paper_report(dir + "/paper", paper);
  ASSERT_TRUE(pf.plots_made) << pf.plot_message << "\n" << slurp(dir + "/paper/plots.log");
  EXPECT_GT(fs::file_size(dir + "/paper/fig12.png"), 10000u);
  const Json j = Json::parse(slurp(dir + "/paper/results.json"));
  EXPECT_TRUE(j.find("fig12")->as_array()[0].find("deforming")->as_array()[0].find("passed")
                  ->as_bool());
  EXPECT_NE(j.find("table1")->find("still_circle_r10"), nullptr);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imp::report
