#include "tools/eval/paper_tables.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

namespace imp::eval::paper {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

const ErrorStats& stats_of(const TrackMetrics& t, Quantity q) {
  switch (q) {
    case Quantity::kR:
      return t.r_m;
    case Quantity::kTheta:
      return t.theta_rad;
    case Quantity::kPhi:
      return t.phi_rad;
    case Quantity::kAngle:
      break;
  }
  return t.angle_rad;
}

/// The measured RMSE of a cell in paper units, or NaN when the track or run is absent.
double measured_rmse(const std::optional<RunMetrics>& run, Quantity q, Track t) {
  if (!run) return kNaN;
  const ErrorStats& s = stats_of(run->track(t), q);
  return s.count ? s.rmse * to_paper_unit(q) : kNaN;
}

std::string num(double v, int digits) {
  return std::isfinite(v) ? fmt("%.*f", digits, v) : std::string("—");
}

std::string header_row(const char* first, const auto& columns) {
  std::string h = fmt("| %s |", first);
  std::string sep = "|---|";
  for (const Condition& c : columns) {
    h += fmt(" %s |", c.label);
    sep += "---|";
  }
  return h + "\n" + sep + "\n";
}

constexpr std::array<Track, kTrackCount> kTracks = {Track::kImp, Track::kDvp, Track::kDvpo,
                                                    Track::kRobot};
constexpr std::array<Quantity, kQuantityCount> kQuantities = {Quantity::kR, Quantity::kTheta,
                                                              Quantity::kPhi, Quantity::kAngle};

GoalCheck goal(std::string name, double measured, double limit, bool at_least) {
  GoalCheck g;
  g.name = std::move(name);
  g.measured = measured;
  g.limit = limit;
  g.at_least = at_least;
  g.measured_present = std::isfinite(measured);
  return g;
}

}  // namespace

const char* quantity_name(Quantity q, Track track) {
  switch (q) {
    case Quantity::kR:
      return "r";
    case Quantity::kTheta:
      return "θ";
    case Quantity::kPhi:
      return "φ";
    case Quantity::kAngle:
      break;
  }
  return track == Track::kRobot ? "β" : "α";
}

std::size_t find_table1_condition(PathKind path, double still_radius_m, double frequency_hz) {
  for (std::size_t c = 0; c < kTable1Conditions; ++c) {
    const Condition& k = kTable1Columns[c];
    if (k.path != path) continue;
    if (frequency_hz > 0.0) {
      if (k.frequency_hz > 0.0 && std::abs(k.frequency_hz - frequency_hz) <= 0.01) return c;
    } else if (still_radius_m > 0.0) {
      if (k.still_radius_m > 0.0 && std::abs(k.still_radius_m - still_radius_m) <= 0.002) return c;
    }
  }
  return kTable1Conditions;
}

const char* quantity_unit(Quantity q) { return q == Quantity::kR ? "cm" : "10⁻² rad"; }

// m → cm and rad → 10⁻² rad are both a factor 100.
double to_paper_unit(Quantity /*q*/) { return 100.0; }

std::vector<GoalCheck> check_table1_goals(const Table1Measured& m) {
  std::vector<GoalCheck> goals;
  for (std::size_t c = 0; c < kTable1Conditions; ++c) {
    const auto& run = m.conditions[c];
    if (!run) continue;
    const char* label = kTable1Columns[c].label;
    for (Quantity q : kQuantities) {
      const double imp = measured_rmse(run, q, Track::kImp);
      const double paper_cell = table1(q, Track::kImp, c).rmse;
      const auto qi = static_cast<std::size_t>(q);
      goals.push_back(goal(fmt("Table I %s IMP, %s: ≤ paper/3", quantity_name(q, Track::kImp),
                               label),
                           imp, paper_cell * kImpFractionOfPaper, false));
      goals.push_back(goal(fmt("Table I %s IMP, %s: ≤ %.1f", quantity_name(q, Track::kImp), label,
                               kImpAbsoluteCap[qi]),
                           imp, kImpAbsoluteCap[qi], false));
      const double robot = measured_rmse(run, q, Track::kRobot);
      goals.push_back(goal(fmt("Table I %s Robot, %s: ≤ %.1f", quantity_name(q, Track::kRobot),
                               label, kRobotCap[qi]),
                           robot, kRobotCap[qi], false));
      if (q == Quantity::kR || q == Quantity::kPhi) {
        const double dvpo = measured_rmse(run, q, Track::kDvpo);
        const double ratio = (std::isfinite(dvpo) && imp > 0.0) ? dvpo / imp : kNaN;
        goals.push_back(goal(fmt("Table I %s DVPO/IMP, %s: ≥ %.0f×",
                                 quantity_name(q, Track::kImp), label, kDvpoOverImpMin),
                             ratio, kDvpoOverImpMin, true));
      }
    }
  }
  return goals;
}

std::vector<GoalCheck> check_table2_goals(const Table2Measured& m) {
  std::vector<GoalCheck> goals;
  constexpr const char* kAxes[3] = {"x", "y", "z"};
  for (std::size_t c = 0; c < kTable2Conditions; ++c) {
    if (!m.conditions[c]) continue;
    for (std::size_t a = 0; a < 3; ++a) {
      const ErrorStats& s = m.conditions[c]->axis_m[a];
      const bool have = s.count > 0;
      goals.push_back(goal(fmt("Table II |mean| %s, %s: ≤ %.2f cm", kAxes[a],
                               kTable2Columns[c].label, kTable2MeanCapCm),
                           have ? std::abs(s.mean) * 100.0 : kNaN, kTable2MeanCapCm, false));
      goals.push_back(goal(fmt("Table II std %s, %s: ≤ %.2f cm", kAxes[a],
                               kTable2Columns[c].label, kTable2StdCapCm),
                           have ? s.std * 100.0 : kNaN, kTable2StdCapCm, false));
    }
  }
  return goals;
}

std::vector<GoalCheck> check_table3_goals(const Table3Measured& m) {
  std::vector<GoalCheck> goals;
  for (std::size_t c = 0; c < kTable3Conditions; ++c) {
    if (!m.conditions[c]) continue;
    for (std::size_t qi = 0; qi < 3; ++qi) {
      const auto q = static_cast<Quantity>(qi);
      goals.push_back(goal(fmt("Table III %s IMP, %s: ≤ paper/3", quantity_name(q, Track::kImp),
                               kTable3Columns[c].label),
                           measured_rmse(m.conditions[c], q, Track::kImp),
                           kTable3[qi][0][c].rmse * kImpFractionOfPaper, false));
    }
  }
  return goals;
}

GoalCheck check_force_goal(const ForceBandResult& r, const char* label) {
  GoalCheck g = goal(fmt("Fig. 12 %s: force inside the still band, contact kept, under the "
                         "limit (samples outside the band)",
                         label),
                     static_cast<double>(r.outside_band), 0.0, false);
  if (!r.passed()) g.measured = std::max(g.measured, 1.0);  // fails for lost contact / limit
  return g;
}

std::string format_table1(const Table1Measured& m) {
  std::string out = "Table I — planning and execution RMSE, simulated [paper]\n\n";
  out += header_row("quantity", kTable1Columns);
  for (Quantity q : kQuantities) {
    for (Track t : kTracks) {
      out += fmt("| %s %s [%s] |", quantity_name(q, t), track_name(t), quantity_unit(q));
      for (std::size_t c = 0; c < kTable1Conditions; ++c) {
        out += fmt(" %s [%.1f] |", num(measured_rmse(m.conditions[c], q, t), 2).c_str(),
                   table1(q, t, c).rmse);
      }
      out += "\n";
    }
  }
  out += "\nTable I — mean ± std of the errors, simulated [paper]\n\n";
  out += header_row("quantity", kTable1Columns);
  for (Quantity q : kQuantities) {
    for (Track t : kTracks) {
      out += fmt("| %s %s [%s] |", quantity_name(q, t), track_name(t), quantity_unit(q));
      for (std::size_t c = 0; c < kTable1Conditions; ++c) {
        const Cell& p = table1(q, t, c);
        std::string sim = "—";
        if (m.conditions[c]) {
          const ErrorStats& s = stats_of(m.conditions[c]->track(t), q);
          if (s.count) {
            sim = fmt("%.2f±%.2f", s.mean * to_paper_unit(q), s.std * to_paper_unit(q));
          }
        }
        out += fmt(" %s [%.1f±%.1f] |", sim.c_str(), p.mean, p.std);
      }
      out += "\n";
    }
  }
  return out;
}

std::string format_table2(const Table2Measured& m) {
  std::string out =
      "Table II — physical point tracking through ζ, tool − (point + d·n), mean ± std [cm], "
      "simulated [paper]\n\n| experiment | x | y | z |\n|---|---|---|---|\n";
  for (std::size_t c = 0; c < kTable2Conditions; ++c) {
    out += fmt("| %s |", kTable2Columns[c].label);
    for (std::size_t a = 0; a < 3; ++a) {
      std::string sim = "—";
      if (m.conditions[c] && m.conditions[c]->axis_m[a].count) {
        const ErrorStats& s = m.conditions[c]->axis_m[a];
        sim = fmt("%.2f±%.2f", s.mean * 100.0, s.std * 100.0);
      }
      out += fmt(" %s [%.1f±%.1f] |", sim.c_str(), kTable2[c][a].mean, kTable2[c][a].std);
    }
    out += "\n";
  }
  return out;
}

std::string format_table3(const Table3Measured& m) {
  std::string out =
      "Table III — demonstration replay, RMSE (± std), simulated [paper]\n\n";
  out += header_row("quantity", kTable3Columns);
  constexpr std::array<Track, 2> kRows = {Track::kImp, Track::kRobot};
  for (std::size_t qi = 0; qi < 3; ++qi) {
    const auto q = static_cast<Quantity>(qi);
    for (std::size_t ti = 0; ti < 2; ++ti) {
      const Track t = kRows[ti];
      out += fmt("| %s %s [%s] |", quantity_name(q, t), track_name(t), quantity_unit(q));
      for (std::size_t c = 0; c < kTable3Conditions; ++c) {
        std::string sim = "—";
        if (m.conditions[c]) {
          const ErrorStats& s = stats_of(m.conditions[c]->track(t), q);
          if (s.count) {
            sim = fmt("%.2f (±%.2f)", s.rmse * to_paper_unit(q), s.std * to_paper_unit(q));
          }
        }
        out += fmt(" %s [%.1f (±%.1f)] |", sim.c_str(), kTable3[qi][ti][c].rmse,
                   kTable3[qi][ti][c].std);
      }
      out += "\n";
    }
  }
  return out;
}

std::string format_run(const RunMetrics& m, std::size_t condition) {
  const bool with_paper = condition < kTable1Conditions;
  std::string out =
      with_paper ? fmt("Errors of this run beside the paper's \"%s\" column: RMSE, mean ± std "
                       "(paper in brackets)\n\n| quantity | RMSE | mean ± std | n |\n"
                       "|---|---|---|---|\n",
                       kTable1Columns[condition].label)
                 : std::string("Errors of this run: RMSE, mean ± std\n\n"
                               "| quantity | RMSE | mean ± std | n |\n|---|---|---|---|\n");
  for (Quantity q : kQuantities) {
    for (Track t : kTracks) {
      const ErrorStats& s = stats_of(m.track(t), q);
      if (!s.count) continue;
      const double k = to_paper_unit(q);
      std::string rmse = fmt("%.3f", s.rmse * k);
      std::string ms = fmt("%.3f±%.3f", s.mean * k, s.std * k);
      if (with_paper) {
        const Cell& p = table1(q, t, condition);
        rmse += fmt(" [%.1f]", p.rmse);
        ms += fmt(" [%.1f±%.1f]", p.mean, p.std);
      }
      out += fmt("| %s %s [%s] | %s | %s | %zu |\n", quantity_name(q, t), track_name(t),
                 quantity_unit(q), rmse.c_str(), ms.c_str(), s.count);
    }
  }
  out += fmt("\n%zu samples; %zu rejected (non-finite %zu, bad radius %zu, no material point "
             "%zu); φ not counted near the pole in %zu\n",
             m.samples, m.rejected(), m.rejected_non_finite, m.rejected_bad_radius,
             m.rejected_missing_material_point, m.phi_skipped_near_pole);
  return out;
}

std::string format_goals(const std::vector<GoalCheck>& goals) {
  std::string out;
  std::size_t met = 0;
  for (const GoalCheck& g : goals) {
    if (g.passed()) ++met;
    out += fmt("- %s %s: %s (%s %.3g)\n", g.passed() ? "PASS" : "FAIL", g.name.c_str(),
               g.measured_present ? fmt("%.3g", g.measured).c_str() : "not measured",
               g.at_least ? "need ≥" : "need ≤", g.limit);
  }
  out += fmt("\n%zu of %zu goals met\n", met, goals.size());
  return out;
}

}  // namespace imp::eval::paper
