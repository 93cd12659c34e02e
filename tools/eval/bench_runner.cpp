#include "tools/eval/bench_runner.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "tools/eval/process.hpp"

namespace imp::eval {
namespace fs = std::filesystem;
using report::Json;
namespace {

constexpr const char* kBaselineSuffix = "_Baseline";

double to_ns(double v, const std::string& unit) {
  if (unit == "ns") return v;
  if (unit == "us") return v * 1e3;
  if (unit == "ms") return v * 1e6;
  if (unit == "s") return v * 1e9;
  return v;
}

std::string first_segment(const std::string& name) { return name.substr(0, name.find('/')); }

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Escapes a benchmark name for Google Benchmark's --benchmark_filter regex.
std::string regex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::strchr("\\^$.|?*+()[]{}", c)) out += '\\';
    out += c;
  }
  return out;
}

std::string make_temp_dir() {
  char tmpl[] = "/tmp/imp-bench-XXXXXX";
  const char* d = mkdtemp(tmpl);
  if (!d) throw std::runtime_error("cannot create a temporary folder in /tmp");
  return d;
}

/// Pads to `width` display columns (UTF-8: continuation bytes take no column).
std::string pad(const std::string& s, std::size_t width, bool right) {
  std::size_t cols = 0;
  for (const char c : s) cols += (static_cast<unsigned char>(c) & 0xC0) != 0x80 ? 1 : 0;
  const std::string fill(cols < width ? width - cols : 0, ' ');
  return right ? fill + s : s + fill;
}

}  // namespace

std::string format_duration_ns(double ns) {
  char buf[64];
  if (!std::isfinite(ns)) return "—";
  if (ns < 1e3) {
    std::snprintf(buf, sizeof buf, "%.1f ns", ns);
  } else if (ns < 1e6) {
    std::snprintf(buf, sizeof buf, "%.2f µs", ns / 1e3);
  } else if (ns < 1e9) {
    std::snprintf(buf, sizeof buf, "%.2f ms", ns / 1e6);
  } else {
    std::snprintf(buf, sizeof buf, "%.2f s", ns / 1e9);
  }
  return buf;
}

std::vector<std::string> find_bench_executables(const std::string& build_dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(build_dir, ec)) {
    throw std::runtime_error("build folder " + build_dir + " does not exist");
  }
  fs::recursive_directory_iterator it(build_dir, fs::directory_options::skip_permission_denied, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path& p = it->path();
    if (it->is_directory(ec) && p.filename() == "CMakeFiles") {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(ec)) continue;
    if (!ends_with(p.filename().string(), "_bench")) continue;
    if (access(p.c_str(), X_OK) != 0) continue;
    out.push_back(p.string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string baseline_of(const std::string& name, const std::vector<std::string>& names) {
  const std::string seg = first_segment(name);
  if (ends_with(seg, kBaselineSuffix)) return {};
  const std::string rest = name.substr(seg.size());
  const std::string exact = seg + kBaselineSuffix + rest;
  const std::string family = seg + kBaselineSuffix;
  if (std::find(names.begin(), names.end(), exact) != names.end()) return exact;
  if (std::find(names.begin(), names.end(), family) != names.end()) return family;
  return {};
}

std::vector<BenchResult> parse_benchmark_json(const std::string& executable,
                                              const std::string& json_text) {
  const Json doc = Json::parse(json_text);
  const Json* list = doc.find("benchmarks");
  if (!list || !list->is_array()) {
    throw std::runtime_error(executable + ": JSON output has no \"benchmarks\" array");
  }
  static const std::set<std::string> kStandardKeys = {
      "name", "family_index", "per_family_instance_index", "run_name", "run_type",
      "repetitions", "repetition_index", "threads", "iterations", "real_time", "cpu_time",
      "time_unit", "aggregate_name", "aggregate_unit", "error_occurred", "error_message",
      "label", "bytes_per_second", "items_per_second"};
  std::vector<BenchResult> results;
  auto find_or_add = [&](const std::string& run_name) -> BenchResult& {
    for (BenchResult& r : results) {
      if (r.name == run_name) return r;
    }
    BenchResult r;
    r.executable = executable;
    r.name = run_name;
    results.push_back(r);
    return results.back();
  };
  // With repetitions: take the "median" aggregate. Without: the single iteration row.
  bool any_aggregate = false;
  for (const Json& b : list->as_array()) {
    const Json* type = b.find("run_type");
    if (type && type->is_string() && type->as_string() == "aggregate") any_aggregate = true;
  }
  for (const Json& b : list->as_array()) {
    const Json* name = b.find("run_name");
    if (!name) name = b.find("name");
    if (!name || !name->is_string()) continue;
    if (const Json* e = b.find("error_occurred"); e && e->is_bool() && e->as_bool()) continue;
    const Json* type = b.find("run_type");
    const std::string run_type = type && type->is_string() ? type->as_string() : "iteration";
    if (any_aggregate) {
      const Json* agg = b.find("aggregate_name");
      if (run_type != "aggregate" || !agg || !agg->is_string() || agg->as_string() != "median") {
        if (run_type == "iteration") ++find_or_add(name->as_string()).repetitions;
        continue;
      }
    } else if (run_type != "iteration") {
      continue;
    }
    const Json* rt = b.find("real_time");
    const Json* ct = b.find("cpu_time");
    const Json* unit = b.find("time_unit");
    if (!rt || !rt->is_number()) continue;
    const std::string u = unit && unit->is_string() ? unit->as_string() : "ns";
    BenchResult& r = find_or_add(name->as_string());
    r.median_ns = to_ns(rt->as_number(), u);
    r.cpu_median_ns = ct && ct->is_number() ? to_ns(ct->as_number(), u) : r.median_ns;
    if (!any_aggregate) {
      r.repetitions = 1;
    } else if (const Json* reps = b.find("repetitions"); reps && reps->is_number()) {
      r.repetitions = static_cast<std::size_t>(reps->as_number());
    }
    r.counters.clear();
    for (const auto& [k, v] : b.as_object()) {
      if (kStandardKeys.count(k) || !v.is_number()) continue;
      r.counters.emplace_back(k, v.as_number());
    }
    for (const char* k : {"items_per_second", "bytes_per_second"}) {
      if (const Json* v = b.find(k); v && v->is_number()) r.counters.emplace_back(k, v->as_number());
    }
  }
  // Keep only rows that got a time (repetition counts of unmatched names are dropped).
  results.erase(std::remove_if(results.begin(), results.end(),
                               [](const BenchResult& r) { return !(r.median_ns > 0.0); }),
                results.end());
  std::vector<std::string> names;
  for (const BenchResult& r : results) names.push_back(r.name);
  for (BenchResult& r : results) {
    r.is_baseline = ends_with(first_segment(r.name), kBaselineSuffix);
    r.baseline = baseline_of(r.name, names);
    if (!r.baseline.empty()) {
      for (const BenchResult& b : results) {
        if (b.name == r.baseline) r.baseline_ns = b.median_ns;
      }
    }
  }
  return results;
}

BenchRun run_benchmarks(const BenchOptions& options, void (*progress)(const std::string&)) {
  BenchRun run;
  run.realtime_priority = options.realtime_priority;
  run.executables_found = find_bench_executables(options.build_dir);
  std::optional<std::regex> re;
  if (!options.filter.empty()) {
    try {
      re.emplace(options.filter, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw std::runtime_error("--filter '" + options.filter + "' is not a valid regex: " +
                               e.what());
    }
  }
  const std::string work = options.work_dir.empty() ? make_temp_dir() : options.work_dir;
  if (!options.work_dir.empty()) fs::create_directories(work);
  for (std::size_t i = 0; i < run.executables_found.size(); ++i) {
    const std::string& exe = run.executables_found[i];
    const std::string base = fs::path(exe).filename().string();
    std::string error;
    // 1. list the benchmarks, filter them here (so the regex dialect is ours).
    const std::string list_path = work + "/" + base + ".list";
    int rc = run_process({exe, "--benchmark_list_tests=true"}, list_path, "", 60.0, error);
    if (rc != 0) {
      run.problems.push_back(base + ": --benchmark_list_tests failed (" +
                             (error.empty() ? "exit " + std::to_string(rc) : error) + ")");
      continue;
    }
    std::vector<std::string> all, chosen;
    std::stringstream ls(read_file(list_path));
    for (std::string line; std::getline(ls, line);) {
      if (!line.empty()) all.push_back(line);
    }
    for (const std::string& n : all) {
      if (!re || std::regex_search(base + "/" + n, *re)) chosen.push_back(n);
    }
    if (chosen.empty()) continue;
    // Baselines of the chosen ones come along.
    for (std::size_t k = 0, n0 = chosen.size(); k < n0; ++k) {
      const std::string b = baseline_of(chosen[k], all);
      if (!b.empty() && std::find(chosen.begin(), chosen.end(), b) == chosen.end()) {
        chosen.push_back(b);
      }
    }
    std::vector<std::string> argv;
    if (options.realtime_priority > 0) {
      const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
      argv = {"chrt", "-f", std::to_string(options.realtime_priority), "taskset", "-c",
              std::to_string(cpus > 0 ? cpus - 1 : 0)};
    }
    argv.push_back(exe);
    argv.push_back("--benchmark_format=json");
    if (options.repetitions > 1) {
      argv.push_back("--benchmark_repetitions=" + std::to_string(options.repetitions));
      argv.push_back("--benchmark_report_aggregates_only=true");
    }
    if (options.min_time_s > 0.0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "--benchmark_min_time=%g", options.min_time_s);
      argv.push_back(buf);
    }
    if (chosen.size() != all.size()) {
      std::string f = "^(";
      for (std::size_t k = 0; k < chosen.size(); ++k) f += (k ? "|" : "") + regex_escape(chosen[k]);
      argv.push_back("--benchmark_filter=" + f + ")$");
    }
    if (progress) {
      progress("[" + std::to_string(i + 1) + "/" + std::to_string(run.executables_found.size()) +
               "] " + base + " (" + std::to_string(chosen.size()) + " benchmarks)");
    }
    const std::string out_path = work + "/" + base + ".json";
    const std::string err_path = work + "/" + base + ".stderr";
    rc = run_process(argv, out_path, err_path, options.timeout_s, error);
    if (rc != 0) {
      run.problems.push_back(base + ": " + (error.empty() ? "exit " + std::to_string(rc) : error) +
                             " (stderr: " + err_path + ")");
      continue;
    }
    try {
      for (BenchResult& r : parse_benchmark_json(base, read_file(out_path))) {
        run.results.push_back(std::move(r));
      }
    } catch (const std::exception& e) {
      run.problems.push_back(base + ": " + e.what());
    }
  }
  if (options.work_dir.empty()) {
    std::error_code ec;
    fs::remove_all(work, ec);
  }
  return run;
}

std::string format_bench_table(const BenchRun& run) {
  std::size_t w = 9;
  for (const BenchResult& r : run.results) {
    w = std::max(w, r.executable.size() + 2 + r.name.size());
  }
  std::string out;
  if (run.realtime_priority > 0) {
    out += "(each executable under SCHED_FIFO priority " + std::to_string(run.realtime_priority) +
           ", pinned to one CPU)\n";
  }
  out += pad("benchmark", w, false) + "  " + pad("median", 12, true) + "  " +
                    pad("baseline", 12, true) + "  " + pad("ratio", 10, true) + "  counters\n";
  out += std::string(w + 2 + 12 + 2 + 12 + 2 + 10 + 10, '-') + "\n";
  for (const BenchResult& r : run.results) {
    std::string counters;
    for (const auto& [k, v] : r.counters) {
      char c[96];
      std::snprintf(c, sizeof c, "%s%s=%.4g", counters.empty() ? "" : " ", k.c_str(), v);
      counters += c;
    }
    std::string ratio = r.is_baseline ? "(baseline)" : "—";
    if (const auto q = r.ratio()) {
      char c[32];
      std::snprintf(c, sizeof c, "%.3g×", *q);
      ratio = c;
    }
    out += pad(r.executable + ": " + r.name, w, false) + "  " +
           pad(format_duration_ns(r.median_ns), 12, true) + "  " +
           pad(r.baseline_ns ? format_duration_ns(*r.baseline_ns) : "—", 12, true) + "  " +
           pad(ratio, 10, true) + "  " + counters + "\n";
  }
  if (run.results.empty()) out += "(no benchmark ran)\n";
  for (const std::string& p : run.problems) out += "problem: " + p + "\n";
  return out;
}

Json bench_json(const BenchRun& run) {
  Json j = Json::object();
  j.set("schema", "imp-bench/1");
  j.set("realtime_priority", run.realtime_priority);
  Json list = Json::array();
  for (const BenchResult& r : run.results) {
    Json o = Json::object();
    o.set("executable", r.executable);
    o.set("name", r.name);
    o.set("median_ns", r.median_ns);
    o.set("cpu_median_ns", r.cpu_median_ns);
    o.set("repetitions", r.repetitions);
    o.set("is_baseline", r.is_baseline);
    o.set("baseline", r.baseline.empty() ? Json() : Json(r.baseline));
    o.set("baseline_ns", r.baseline_ns ? Json(*r.baseline_ns) : Json());
    const auto q = r.ratio();
    o.set("ratio", q ? Json(*q) : Json());
    Json c = Json::object();
    for (const auto& [k, v] : r.counters) c.set(k, v);
    o.set("counters", c);
    list.push(o);
  }
  j.set("benchmarks", list);
  Json probs = Json::array();
  for (const std::string& p : run.problems) probs.push(p);
  j.set("problems", probs);
  Json exes = Json::array();
  for (const std::string& e : run.executables_found) exes.push(e);
  j.set("executables", exes);
  return j;
}

}  // namespace imp::eval
