// The paper's published figures (Tables I–III of Sec. V) and the goals of DESIGN.md §9, as
// data, with printers that put a simulated run's figures beside them.
//
// Units as the paper prints them: r in cm; θ, φ, α, β in 10⁻² rad; Table II in cm. The
// measured side (RunMetrics) is in metres and radians and is converted when printed.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "tools/eval/metrics.hpp"

namespace imp::eval::paper {

/// RMSE and mean ± std of one cell, in the paper's units.
struct Cell {
  double rmse;
  double mean;
  double std;
};

/// The quantities of Table I. kAngle is α for the planning rows, β for the Robot row.
enum class Quantity : int { kR = 0, kTheta = 1, kPhi = 2, kAngle = 3 };
inline constexpr std::size_t kQuantityCount = 4;
/// "r", "θ", "φ", "α" ("β" for the Robot track).
const char* quantity_name(Quantity q, Track track);
/// "cm" or "10⁻² rad".
const char* quantity_unit(Quantity q);
/// Factor from SI (m, rad) to the paper's unit.
double to_paper_unit(Quantity q);

enum class PathKind { kCircle, kCombined };

/// One experimental condition (a column of Table I or Table III).
struct Condition {
  const char* label;      ///< short column label, e.g. "St. circ. R=10"
  const char* key;        ///< machine key, e.g. "still_circle_r10"
  PathKind path;
  double still_radius_m;  ///< > 0: still balloon of this radius
  double frequency_hz;    ///< > 0: deforming between R_min and R_max at this rate
};

inline constexpr std::size_t kTable1Conditions = 8;
inline constexpr std::array<Condition, kTable1Conditions> kTable1Columns = {{
    {"St. circ. R=10", "still_circle_r10", PathKind::kCircle, 0.10, 0.0},
    {"St. circ. R=11", "still_circle_r11", PathKind::kCircle, 0.11, 0.0},
    {"Def. circ. 0.25 Hz", "deforming_circle_025hz", PathKind::kCircle, 0.0, 0.25},
    {"Def. circ. 0.5 Hz", "deforming_circle_05hz", PathKind::kCircle, 0.0, 0.5},
    {"St. comb. R=10", "still_combined_r10", PathKind::kCombined, 0.10, 0.0},
    {"St. comb. R=11", "still_combined_r11", PathKind::kCombined, 0.11, 0.0},
    {"Def. comb. 0.25 Hz", "deforming_combined_025hz", PathKind::kCombined, 0.0, 0.25},
    {"Def. comb. 0.5 Hz", "deforming_combined_05hz", PathKind::kCombined, 0.0, 0.5},
}};

/// The Table I column of a scenario: the path kind, a still radius (> 0) or a deformation
/// frequency (> 0). Matches within 2 mm / 0.01 Hz; returns kTable1Conditions when none fits.
[[nodiscard]] std::size_t find_table1_condition(PathKind path, double still_radius_m,
                                                double frequency_hz);

/// Table I: kTable1[quantity][track][condition]. Every (quantity, track) pair is published
/// (α for IMP/DVP/DVPO, β for Robot).
using Table1Row = std::array<Cell, kTable1Conditions>;
inline constexpr std::array<std::array<Table1Row, kTrackCount>, kQuantityCount> kTable1 = {{
    // r [cm]
    {{
        {{{0.3, 0.3, 0.1}, {0.5, 0.5, 0.1}, {0.3, 0.3, 0.1}, {0.3, 0.3, 0.1},
          {0.2, 0.2, 0.1}, {0.5, 0.5, 0.1}, {0.3, 0.3, 0.1}, {0.3, 0.3, 0.1}}},  // IMP
        {{{0.3, 0.3, 0.3}, {0.5, 0.2, 0.7}, {0.8, 0.4, 0.8}, {1.3, 0.7, 0.6},
          {0.3, 0.5, 0.4}, {0.3, 0.2, 0.5}, {0.7, -0.7, 0.4}, {1.0, -0.7, 0.2}}},  // DVP
        {{{2.4, 0.6, 2.3}, {2.5, 1.6, 1.9}, {2.7, 0.9, 2.8}, {2.8, 1.9, 2.5},
          {1.2, 0.8, 0.9}, {1.0, 0.5, 0.7}, {1.4, 0.9, 1.0}, {1.4, 0.7, 0.7}}},  // DVPO
        {{{1.0, 0.6, 0.3}, {1.1, 0.8, 0.3}, {1.0, 1.0, 0.3}, {1.0, 1.0, 0.3},
          {0.9, 0.6, 0.2}, {1.1, 0.8, 0.2}, {1.0, 0.9, 0.3}, {1.0, 0.9, 0.4}}},  // Robot
    }},
    // θ [10⁻² rad]
    {{
        {{{1.3, -1.2, 0.3}, {1.2, -1.7, 0.3}, {1.2, -1.1, 0.6}, {1.2, -1.2, 0.3},
          {1.3, -1.2, 0.6}, {1.4, -1.5, 0.7}, {1.3, -1.1, 0.6}, {1.3, -1.1, 0.6}}},
        {{{3.8, -3.1, 2.1}, {3.5, 1.2, 2.2}, {4.6, -2.3, 4.3}, {7.5, 3.2, 3.4},
          {4.4, -1.1, 5.3}, {3.8, 1.0, 2.6}, {6.0, -0.3, 3.3}, {8.1, -0.5, 3.7}}},
        {{{9.3, 1.6, 9.2}, {10.1, 2.6, 9.8}, {9.7, 1.6, 8.6}, {10.5, 2.8, 8.3},
          {12.5, -3.1, 12.0}, {12.2, 0.6, 12.0}, {13.0, -3.6, 12.0}, {13.3, 2.2, 13.0}}},
        {{{3.9, -2.9, 0.9}, {3.5, -3.2, 0.8}, {2.8, -2.5, 2.9}, {3.0, -2.8, 1.0},
          {4.3, -2.6, 3.0}, {4.6, -2.8, 2.7}, {3.8, -2.5, 2.9}, {3.8, -2.5, 2.9}}},
    }},
    // φ [10⁻² rad]
    {{
        {{{1.8, -0.6, 1.0}, {1.2, -0.5, 1.0}, {3.0, -0.3, 1.6}, {2.7, 0.5, 1.0},
          {1.8, 1.2, 1.4}, {1.9, 1.2, 1.5}, {1.6, 0.4, 1.2}, {1.6, -0.2, 1.6}}},
        {{{7.6, -0.7, 4.7}, {7.0, -1.5, 6.0}, {10.6, -2.8, 8.2}, {9.0, 0.9, 8.9},
          {6.1, 2.8, 7.1}, {7.4, 4.2, 7.7}, {7.0, 0.8, 8.3}, {7.2, 0.8, 8.3}}},
        {{{45.9, 24.0, 47.0}, {51.5, 22.0, 56.0}, {47.8, 29.0, 48.0}, {51.9, 26.0, 68.0},
          {73.5, 54.0, 64.0}, {71.0, 39.0, 71.0}, {74.2, 57.0, 64.0}, {73.2, 34.0, 72.0}}},
        {{{3.9, 0.1, 2.9}, {3.5, 0.6, 2.4}, {5.0, 0.9, 5.9}, {6.5, -5.2, 3.9},
          {4.3, 0.4, 2.2}, {4.6, 0.6, 2.6}, {6.0, 1.4, 5.9}, {6.0, 2.1, 8.2}}},
    }},
    // α (IMP, DVP, DVPO) and β (Robot) [10⁻² rad]
    {{
        {{{2.7, 3.7, 0.9}, {2.2, 4.1, 0.6}, {2.5, 3.5, 1.2}, {2.5, 3.6, 1.4},
          {3.0, 2.8, 1.0}, {3.1, 3.1, 1.2}, {3.0, 2.8, 1.0}, {3.0, 2.8, 1.0}}},
        {{{5.6, 4.4, 3.5}, {5.8, 3.4, 7.1}, {5.7, 6.4, 6.3}, {6.1, 4.4, 7.6},
          {5.4, 4.6, 2.8}, {4.7, 2.8, 2.4}, {8.8, 3.5, 2.5}, {9.7, 3.7, 3.2}}},
        {{{24.6, 23.0, 8.1}, {25.0, 24.0, 6.9}, {24.6, 26.0, 8.6}, {25.6, 25.0, 7.1},
          {21.8, 20.0, 8.2}, {20.6, 20.0, 6.4}, {22.6, 21.0, 8.7}, {21.8, 22.0, 5.1}}},
        {{{3.8, 3.7, 1.0}, {3.6, 3.4, 1.1}, {3.7, 4.7, 6.8}, {3.9, 4.6, 6.5},
          {6.1, 5.5, 2.5}, {5.5, 5.1, 2.2}, {5.6, 5.2, 2.2}, {5.7, 5.3, 2.3}}},
    }},
}};

[[nodiscard]] constexpr const Cell& table1(Quantity q, Track t, std::size_t condition) {
  return kTable1[static_cast<std::size_t>(q)][static_cast<std::size_t>(t)][condition];
}

/// Table II: physical point tracking through ζ, mean ± std per axis [cm].
struct AxisCell {
  double mean;
  double std;
};
inline constexpr std::size_t kTable2Conditions = 2;
inline constexpr std::array<Condition, kTable2Conditions> kTable2Columns = {{
    {"f = 0.25 Hz", "point_tracking_025hz", PathKind::kCircle, 0.0, 0.25},
    {"f = 0.5 Hz", "point_tracking_05hz", PathKind::kCircle, 0.0, 0.5},
}};
inline constexpr std::array<std::array<AxisCell, 3>, kTable2Conditions> kTable2 = {{
    {{{0.0, 0.1}, {0.0, 0.1}, {0.2, 0.3}}},
    {{{0.0, 0.1}, {0.0, 0.1}, {0.1, 0.4}}},
}};

/// Table III: demonstration recorded on a still R = 11 cm balloon, replayed; RMSE (± std).
/// Quantities r, θ, φ only; tracks IMP and Robot only.
struct RmseStd {
  double rmse;
  double std;
};
inline constexpr std::size_t kTable3Conditions = 3;
inline constexpr std::array<Condition, kTable3Conditions> kTable3Columns = {{
    {"Still R=10", "demo_still_r10", PathKind::kCombined, 0.10, 0.0},
    {"Def. 0.25 Hz", "demo_deforming_025hz", PathKind::kCombined, 0.0, 0.25},
    {"Def. 0.5 Hz", "demo_deforming_05hz", PathKind::kCombined, 0.0, 0.5},
}};
/// kTable3[quantity r/θ/φ][0 = IMP, 1 = Robot][condition]
inline constexpr std::array<std::array<std::array<RmseStd, kTable3Conditions>, 2>, 3> kTable3 = {{
    {{{{{0.2, 0.0}, {0.3, 0.0}, {0.3, 0.1}}}, {{{0.9, 0.3}, {1.1, 1.1}, {1.0, 0.9}}}}},
    {{{{{1.6, 0.8}, {1.6, 0.9}, {1.6, 0.9}}}, {{{5.1, 3.7}, {8.6, 6.0}, {8.2, 7.3}}}}},
    {{{{{1.3, 1.3}, {1.5, 1.7}, {1.5, 1.5}}}, {{{7.6, 5.0}, {14.8, 9.4}, {14.4, 10.4}}}}},
}};

// ---- DESIGN.md §9 goals (paper units) ----------------------------------------------------------
inline constexpr double kImpFractionOfPaper = 1.0 / 3.0;  ///< IMP cell ≤ paper cell / 3
/// Absolute caps on the IMP planning RMSE (r, θ, φ, α), from the issue.
inline constexpr std::array<double, kQuantityCount> kImpAbsoluteCap = {0.1, 0.4, 0.6, 0.8};
inline constexpr double kDvpoOverImpMin = 5.0;  ///< DVPO RMSE ≥ 5 × IMP in r and φ
/// Caps on the Robot rows (r cm; θ, φ, β 10⁻² rad).
inline constexpr std::array<double, kQuantityCount> kRobotCap = {0.5, 2.0, 3.0, 3.0};
inline constexpr double kTable2MeanCapCm = 0.1;
inline constexpr double kTable2StdCapCm = 0.15;

// ---- measured results and the side-by-side printers -------------------------------------------

/// A simulated reproduction: one RunMetrics per column that was run (absent: not run).
struct Table1Measured {
  std::array<std::optional<RunMetrics>, kTable1Conditions> conditions;
};
struct Table2Measured {
  std::array<std::optional<PointTrackingMetrics>, kTable2Conditions> conditions;
};
struct Table3Measured {
  std::array<std::optional<RunMetrics>, kTable3Conditions> conditions;
};

/// One goal of DESIGN.md §9 checked against a measured figure.
struct GoalCheck {
  std::string name;     ///< e.g. "Table I r IMP St. circ. R=10 ≤ paper/3"
  double measured = 0;  ///< paper units; NaN when not measured
  double limit = 0;
  bool at_least = false;  ///< true: measured must be ≥ limit
  bool measured_present = false;
  [[nodiscard]] bool passed() const {
    return measured_present && (at_least ? measured >= limit : measured <= limit);
  }
};

[[nodiscard]] std::vector<GoalCheck> check_table1_goals(const Table1Measured& m);
[[nodiscard]] std::vector<GoalCheck> check_table2_goals(const Table2Measured& m);
[[nodiscard]] std::vector<GoalCheck> check_table3_goals(const Table3Measured& m);
[[nodiscard]] GoalCheck check_force_goal(const ForceBandResult& r, const char* label);

/// Markdown tables: every cell "simulated [paper]" — RMSE, then a second table with
/// mean ± std. Cells not run print "—".
[[nodiscard]] std::string format_table1(const Table1Measured& m);
[[nodiscard]] std::string format_table2(const Table2Measured& m);
[[nodiscard]] std::string format_table3(const Table3Measured& m);
/// One scenario's metrics beside one paper column (`condition` < kTable1Conditions), or
/// beside nothing when condition is out of range.
[[nodiscard]] std::string format_run(const RunMetrics& m, std::size_t condition);
/// A Markdown list "PASS/FAIL name: measured (limit)"; "n of m goals met" at the end.
[[nodiscard]] std::string format_goals(const std::vector<GoalCheck>& goals);

}  // namespace imp::eval::paper
