// The paper's tables as data, the goal checks of DESIGN.md §9 and the side-by-side printers.
#include "tools/eval/paper_tables.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace imp::eval::paper {
namespace {

/// A run whose every track has the given RMSE (SI units) in every quantity (mean = rmse).
RunMetrics uniform_run(double imp_si, double dvpo_si, double robot_si) {
  RunMetrics m;
  m.samples = 10;
  auto fill = [](TrackMetrics& t, double v) {
    for (ErrorStats* s : {&t.r_m, &t.theta_rad, &t.phi_rad, &t.angle_rad}) {
      s->count = 10;
      s->rmse = v;
      s->mean = v;
      s->std = 0.0;
    }
  };
  fill(m.tracks[static_cast<std::size_t>(Track::kImp)], imp_si);
  fill(m.tracks[static_cast<std::size_t>(Track::kDvpo)], dvpo_si);
  fill(m.tracks[static_cast<std::size_t>(Track::kRobot)], robot_si);
  return m;
}

const GoalCheck* find(const std::vector<GoalCheck>& goals, const std::string& name) {
  auto it = std::find_if(goals.begin(), goals.end(),
                         [&](const GoalCheck& g) { return g.name == name; });
  return it == goals.end() ? nullptr : &*it;
}

TEST(PaperTables, HoldThePublishedFigures) {
  EXPECT_DOUBLE_EQ(table1(Quantity::kR, Track::kImp, 1).rmse, 0.5);
  EXPECT_DOUBLE_EQ(table1(Quantity::kPhi, Track::kDvpo, 6).rmse, 74.2);
  EXPECT_DOUBLE_EQ(table1(Quantity::kAngle, Track::kRobot, 4).rmse, 6.1);
  EXPECT_DOUBLE_EQ(table1(Quantity::kTheta, Track::kDvp, 7).mean, -0.5);
  EXPECT_DOUBLE_EQ(kTable2[0][2].mean, 0.2);
  EXPECT_DOUBLE_EQ(kTable3[2][1][1].rmse, 14.8);
  // The paper's RMSE ≈ sqrt(mean² + std²) where its rounding allows (IMP r rows).
  for (std::size_t c = 0; c < kTable1Conditions; ++c) {
    const Cell& cell = table1(Quantity::kR, Track::kImp, c);
    EXPECT_NEAR(cell.rmse, std::hypot(cell.mean, cell.std), 0.06) << c;
  }
}

TEST(PaperTables, FindsTheColumnOfAScenario) {
  EXPECT_EQ(find_table1_condition(PathKind::kCircle, 0.0, 0.5), 3u);
  EXPECT_EQ(find_table1_condition(PathKind::kCombined, 0.11, 0.0), 5u);
  EXPECT_EQ(find_table1_condition(PathKind::kCircle, 0.105, 0.0), kTable1Conditions);
  EXPECT_EQ(find_table1_condition(PathKind::kCombined, 0.0, 0.3), kTable1Conditions);
}

TEST(PaperTables, GoalsPassWhenImpIsATenthOfThePaper) {
  Table1Measured m;
  // 0.0002 m = 0.02 cm and 0.0002 rad = 0.02 ×10⁻² rad: under every third of the paper.
  m.conditions[0] = uniform_run(0.0002, 0.0020, 0.001);
  const auto goals = check_table1_goals(m);
  ASSERT_FALSE(goals.empty());
  for (const auto& g : goals) EXPECT_TRUE(g.passed()) << g.name << " " << g.measured;
  const GoalCheck* ratio = find(goals, "Table I r DVPO/IMP, St. circ. R=10: ≥ 5×");
  ASSERT_NE(ratio, nullptr);
  EXPECT_NEAR(ratio->measured, 10.0, 1e-9);
}

TEST(PaperTables, GoalsFailWithTheMeasuredValue) {
  Table1Measured m;
  m.conditions[3] = uniform_run(0.002, 0.004, 0.01);  // IMP r 0.2 cm > 0.1; DVPO only 2×
  const auto goals = check_table1_goals(m);
  const GoalCheck* r = find(goals, "Table I r IMP, Def. circ. 0.5 Hz: ≤ paper/3");
  ASSERT_NE(r, nullptr);
  EXPECT_FALSE(r->passed());
  EXPECT_NEAR(r->measured, 0.2, 1e-12);
  EXPECT_NEAR(r->limit, 0.1, 1e-12);
  const GoalCheck* ratio = find(goals, "Table I φ DVPO/IMP, Def. circ. 0.5 Hz: ≥ 5×");
  ASSERT_NE(ratio, nullptr);
  EXPECT_FALSE(ratio->passed());
  EXPECT_NE(format_goals(goals).find("FAIL"), std::string::npos);
}

TEST(PaperTables, MissingTrackIsNotMeasuredAndFails) {
  Table1Measured m;
  RunMetrics run = uniform_run(0.0001, 0.001, 0.001);
  run.tracks[static_cast<std::size_t>(Track::kRobot)] = TrackMetrics{};
  m.conditions[0] = run;
  const auto goals = check_table1_goals(m);
  const GoalCheck* robot = find(goals, "Table I r Robot, St. circ. R=10: ≤ 0.5");
  ASSERT_NE(robot, nullptr);
  EXPECT_FALSE(robot->measured_present);
  EXPECT_FALSE(robot->passed());
}

TEST(PaperTables, PrintersPutSimulatedBesidePaper) {
  Table1Measured m;
  m.conditions[1] = uniform_run(0.0004, 0.01, 0.002);
  const std::string t = format_table1(m);
  EXPECT_NE(t.find("| r IMP [cm] | — [0.3] | 0.04 [0.5] |"), std::string::npos) << t;
  EXPECT_NE(t.find("β Robot"), std::string::npos);
  Table2Measured t2;
  PointTrackingMetrics p;
  p.samples = 5;
  p.axis_m[2] = ErrorStats{5, 0.001, 0.0005, 0.0008};
  t2.conditions[1] = p;
  EXPECT_NE(format_table2(t2).find("0.05±0.08 [0.1±0.4]"), std::string::npos) << format_table2(t2);
  const auto g2 = check_table2_goals(t2);
  EXPECT_EQ(g2.size(), 6u);
  Table3Measured t3;
  t3.conditions[0] = uniform_run(0.0005, 0, 0.003);
  EXPECT_NE(format_table3(t3).find("0.05 (±0.00) [0.2 (±0.0)]"), std::string::npos);
  EXPECT_NE(format_run(*m.conditions[1], 1).find("[0.5]"), std::string::npos);
}

}  // namespace
}  // namespace imp::eval::paper
