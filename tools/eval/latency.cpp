#include "tools/eval/latency.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "shared/rt/clock.hpp"
#include "target/control/loop.hpp"
#include "tools/eval/process.hpp"
#include "tools/eval/target_loop_latency.hpp"
#include "tools/report/report.hpp"

namespace imp::eval {
namespace fs = std::filesystem;
using report::Json;
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::size_t kPrefaultBytes = 256 * 1024;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * kNsPerS + ts.tv_nsec;
}

timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = ns / kNsPerS;
  ts.tv_nsec = ns % kNsPerS;
  return ts;
}

std::string grant_howto(int priority) {
  char buf[1200];
  std::snprintf(
      buf, sizeof buf,
      "SCHED_FIFO at priority %d is needed for both the loop and cyclictest. Grant it by one of:\n"
      "  - run as root (sudo imp latency ...);\n"
      "  - give the binary the capabilities: sudo setcap cap_sys_nice,cap_ipc_lock+ep "
      "$(command -v imp)\n"
      "    (and for cyclictest: sudo setcap cap_sys_nice,cap_ipc_lock+ep "
      "$(command -v cyclictest));\n"
      "  - raise the limits of your user: add to /etc/security/limits.d/99-realtime.conf\n"
      "      <user>  -  rtprio   %d\n      <user>  -  memlock  unlimited\n"
      "    then log in again (check with: ulimit -r);\n"
      "  - in a container: docker run --cap-add SYS_NICE --ulimit rtprio=99 "
      "--ulimit memlock=-1 ...",
      priority, std::max(priority, 1));
  return buf;
}

}  // namespace

void validate_latency_options(const LatencyOptions& o) {
  if (!(o.seconds >= 1.0 && o.seconds <= 3600.0)) {
    throw std::invalid_argument("--seconds must be from 1 to 3600, got " +
                                std::to_string(o.seconds));
  }
  if (o.priority < 1 || o.priority > 99) {
    throw std::invalid_argument("--priority must be from 1 to 99, got " +
                                std::to_string(o.priority));
  }
  if (o.period_us < 100 || o.period_us > 1'000'000) {
    throw std::invalid_argument("--period-us must be from 100 to 1000000");
  }
  if (o.work_us < 0 || o.work_us * 2 > o.period_us) {
    throw std::invalid_argument("--work-us must be from 0 to half the period");
  }
  if (o.phase_us < -1 || o.phase_us >= o.period_us) {
    throw std::invalid_argument("--phase-us must be -1 (not aligned) or from 0 to the period "
                                "less 1 µs, got " + std::to_string(o.phase_us));
  }
  if (o.histogram_max_us < 100 || o.histogram_max_us > 1'000'000) {
    throw std::invalid_argument("histogram range must be from 100 µs to 1 s");
  }
}

std::int64_t default_phase_us(std::int64_t period_us, double camera_rate_hz) {
  const std::int64_t half = period_us / 2;
  if (!(camera_rate_hz > 0.0) || !std::isfinite(camera_rate_hz) || period_us <= 0) return half;
  // period / frame period = p / q in lowest terms, the smallest q that fits (up to a million,
  // beyond which every separation is as good); the divisor is then period / p.
  const double x = 1e-6 * static_cast<double>(period_us) * camera_rate_hz;
  const double tolerance = 1e-9 * std::max(1.0, x);
  for (int q = 1; q <= 1'000'000; ++q) {
    const double p = std::round(x * q);
    if (std::abs(x * q - p) > tolerance * q) continue;
    if (p < 2.0) return half;  // p = 1: the divisor is the period itself, no separation is fair
    const double divisor_us = static_cast<double>(period_us) / p;
    const double multiple = std::floor(static_cast<double>(half) / divisor_us + 1e-9);
    return multiple >= 1.0 ? std::llround(multiple * divisor_us) : half;
  }
  return half;
}

namespace {

std::string fmt_us(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

Json stats_json(const LatencyStats& s) {
  Json j = Json::object();
  j.set("count", s.count);
  j.set("p50_us", s.p50_us);
  j.set("p99_us", s.p99_us);
  j.set("p99_9_us", s.p999_us);
  j.set("max_us", s.max_us);
  j.set("mean_us", s.mean_us);
  j.set("min_us", s.min_us);
  j.set("overflows", s.overflows);
  return j;
}

}  // namespace

LatencyStats stats_from_histogram(std::vector<std::uint64_t> histogram, std::uint64_t overflows,
                                  double max_us, double min_us, double mean_us) {
  LatencyStats s;
  s.histogram = std::move(histogram);
  s.overflows = overflows;
  s.max_us = max_us;
  s.min_us = min_us;
  s.mean_us = mean_us;
  std::uint64_t total = overflows;
  for (std::uint64_t c : s.histogram) total += c;
  s.count = total;
  if (total == 0) return s;
  auto quantile = [&](double q) {
    // Nearest rank: the smallest bucket whose cumulative count reaches ceil(q · n).
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
    std::uint64_t cum = 0;
    for (std::size_t i = 0; i < s.histogram.size(); ++i) {
      cum += s.histogram[i];
      if (cum >= std::max<std::uint64_t>(rank, 1)) return static_cast<double>(i);
    }
    return max_us;  // in the overflow
  };
  s.p50_us = quantile(0.5);
  s.p99_us = quantile(0.99);
  s.p999_us = quantile(0.999);
  return s;
}

LatencyStats stats_from_samples_ns(std::vector<std::int64_t> samples_ns,
                                   std::int64_t histogram_max_us) {
  LatencyStats s;
  s.histogram.assign(static_cast<std::size_t>(histogram_max_us) + 1, 0);
  if (samples_ns.empty()) return s;
  std::sort(samples_ns.begin(), samples_ns.end());
  const std::size_t n = samples_ns.size();
  auto at = [&](double q) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
    return static_cast<double>(samples_ns[std::clamp<std::size_t>(rank, 1, n) - 1]) / 1e3;
  };
  s.count = n;
  s.p50_us = at(0.5);
  s.p99_us = at(0.99);
  s.p999_us = at(0.999);
  s.max_us = static_cast<double>(samples_ns.back()) / 1e3;
  s.min_us = static_cast<double>(samples_ns.front()) / 1e3;
  double sum = 0;
  for (std::int64_t v : samples_ns) {
    sum += static_cast<double>(v);
    const std::int64_t us = std::max<std::int64_t>(0, v / 1000);
    if (us > histogram_max_us) {
      ++s.overflows;
    } else {
      ++s.histogram[static_cast<std::size_t>(us)];
    }
  }
  s.mean_us = sum / static_cast<double>(n) / 1e3;
  return s;
}

std::string check_realtime_privileges(int priority) {
  std::string error;
  std::thread probe([&] {
    sched_param sp{};
    sp.sched_priority = priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0) error = std::strerror(rc);
  });
  probe.join();
  if (error.empty()) return {};
  rlimit rl{};
  getrlimit(RLIMIT_RTPRIO, &rl);
  char head[200];
  std::snprintf(head, sizeof head,
                "cannot set SCHED_FIFO priority %d (%s; RLIMIT_RTPRIO is %lld, uid %d).\n",
                priority, error.c_str(), static_cast<long long>(rl.rlim_cur),
                static_cast<int>(getuid()));
  return head + grant_howto(priority);
}

LoopResult run_reference_loop(const LatencyOptions& options) {
  validate_latency_options(options);
  LoopResult result;
  result.label = "reference loop (the target's tick discipline, stand-in compute of " +
                 std::to_string(options.work_us) + " µs)";
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    result.notes += std::string("mlockall failed: ") + std::strerror(errno) + "; ";
  }
  const std::int64_t period_ns = options.period_us * 1000;
  // Inside the window when run_latency gives one (cyclictest's run), else from now on.
  const bool windowed = options.window_end_ns > options.window_start_ns;
  const std::int64_t start_ns = windowed ? std::max(now_ns(), options.window_start_ns) : now_ns();
  const std::int64_t first =
      control::first_deadline_ns(start_ns, period_ns, options.loop_phase_us * 1000);
  const std::int64_t end_ns =
      windowed ? options.window_end_ns
               : first - period_ns + static_cast<std::int64_t>(options.seconds * 1e9);
  const auto ticks =
      end_ns >= first ? static_cast<std::size_t>((end_ns - first) / period_ns) + 1 : 0;
  std::vector<std::int64_t> wake(ticks, 0), compute(ticks, 0);
  std::size_t done = 0;
  std::uint64_t missed = 0;
  std::string thread_error;
  std::thread t([&] {
    sched_param sp{};
    sp.sched_priority = options.priority;
    if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); rc != 0) {
      thread_error = std::string("SCHED_FIFO: ") + std::strerror(rc);
      return;
    }
    if (options.cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(options.cpu, &set);
      if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0) {
        thread_error = "cannot pin to CPU " + std::to_string(options.cpu);
        return;
      }
    }
    {  // Prefault the stack, as the target loop does.
      volatile unsigned char stack[kPrefaultBytes];
      for (std::size_t i = 0; i < kPrefaultBytes; i += 4096) stack[i] = 0;
      (void)stack[0];
    }
    const std::int64_t work_ns = options.work_us * 1000;
    std::int64_t next = first;
    for (std::size_t i = 0; i < ticks && next <= end_ns; ++i) {
      const timespec ts = to_timespec(next);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      const std::int64_t woke = now_ns();
      wake[i] = woke - next;
      // Stand-in compute: spin for work_ns (preemption shows up in the compute time).
      std::int64_t t1 = woke;
      while (t1 - woke < work_ns) t1 = now_ns();
      compute[i] = t1 - woke;
      done = i + 1;
      next += period_ns;
      // A tick that starts a whole period late skips the missed deadlines (no burst).
      const std::int64_t late = now_ns() - next;
      if (late > period_ns) {
        const std::int64_t skip = late / period_ns;
        next += skip * period_ns;
        missed += static_cast<std::uint64_t>(skip);
      }
    }
  });
  t.join();
  if (!thread_error.empty()) {
    throw std::runtime_error(thread_error + "\n" + grant_howto(options.priority));
  }
  wake.resize(done);
  compute.resize(done);
  result.wake = stats_from_samples_ns(std::move(wake), options.histogram_max_us);
  result.compute = stats_from_samples_ns(std::move(compute), options.histogram_max_us);
  result.missed_deadlines = missed;
  return result;
}

LatencyStats parse_cyclictest_histogram(const std::string& text) {
  std::vector<std::uint64_t> hist;
  std::uint64_t overflows = 0;
  double max_us = 0, min_us = 0, avg_us = 0;
  bool have_rows = false, have_max = false;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      auto value_after = [&](const char* key, double& out) {
        const std::size_t k = line.find(key);
        if (k == std::string::npos) return false;
        // Thread columns follow the colon; with one thread there is one value.
        out = std::strtod(line.c_str() + k + std::strlen(key), nullptr);
        return true;
      };
      double v = 0;
      if (value_after("Max Latencies:", v)) {
        max_us = v;
        have_max = true;
      } else if (value_after("Min Latencies:", v)) {
        min_us = v;
      } else if (value_after("Avg Latencies:", v)) {
        avg_us = v;
      } else if (value_after("Histogram Overflows:", v)) {
        overflows = static_cast<std::uint64_t>(v);
      }
      continue;
    }
    unsigned long long bucket = 0, count = 0;
    if (std::sscanf(line.c_str(), "%llu %llu", &bucket, &count) == 2 && bucket < 10'000'000) {
      if (hist.size() <= bucket) hist.resize(bucket + 1, 0);
      hist[bucket] += count;
      have_rows = true;
    }
  }
  if (!have_rows && !have_max) {
    throw std::runtime_error("cyclictest wrote no histogram");
  }
  return stats_from_histogram(std::move(hist), overflows, max_us, min_us, avg_us);
}

LatencyRun run_latency(const LatencyOptions& options) {
  validate_latency_options(options);
  if (const std::string why = check_realtime_privileges(options.priority); !why.empty()) {
    throw std::runtime_error(why);
  }
  if (!program_exists(options.cyclictest)) {
    throw std::runtime_error("cyclictest not found ('" + options.cyclictest +
                             "'): install rt-tests (Debian: apt-get install rt-tests) or give "
                             "--cyclictest PATH");
  }
  LatencyRun run;
  std::string work = options.out_dir;
  bool temp = false;
  if (work.empty()) {
    char tmpl[] = "/tmp/imp-latency-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("cannot create a temporary folder in /tmp");
    work = tmpl;
    temp = true;
  } else {
    std::error_code ec;
    fs::create_directories(work, ec);
    if (ec) throw std::runtime_error("cannot create " + work + ": " + ec.message());
  }
  const std::string hist_path = work + "/cyclictest_histogram.txt";
  const std::string ct_log = work + "/cyclictest.log";
  const bool aligned = options.phase_us >= 0;
  // Aligned, cyclictest waits for the next full second S of CLOCK_MONOTONIC (two when less than
  // 0.1 s is left), and measures N s from S + offset, its first deadline one period later (seen
  // with strace, rt-tests 2.4). It is launched in the first half of a second, so that S is the
  // next one. Its offset and the loop's phase mirror each other about 0 (LatencyOptions).
  const auto seconds = static_cast<long>(std::ceil(options.seconds));
  const std::int64_t cyclictest_phase_us =
      aligned ? (options.period_us - options.phase_us) / 2 : 0;
  std::vector<std::string> argv = {options.cyclictest,
                                   "-q",
                                   "-m",
                                   "-t1",
                                   "-p" + std::to_string(options.priority),
                                   "-i" + std::to_string(options.period_us),
                                   "-D" + std::to_string(seconds),
                                   "-h" + std::to_string(options.histogram_max_us),
                                   "--histfile=" + hist_path};
  if (options.cpu >= 0) argv.push_back("-a" + std::to_string(options.cpu));
  if (aligned) {
    argv.push_back("--secaligned=" + std::to_string(cyclictest_phase_us));
    if (rt::monotonic_ns() % rt::kNsPerSecond >= rt::kNsPerSecond / 2) {
      rt::sleep_until_ns((rt::monotonic_ns() / rt::kNsPerSecond + 1) * rt::kNsPerSecond);
    }
  }
  ChildProcess ct;
  std::string error;
  LatencyOptions timed = options;
  const std::int64_t launch_ns = rt::monotonic_ns();
  timed.window_start_ns =
      aligned ? (launch_ns / rt::kNsPerSecond + 1) * rt::kNsPerSecond + cyclictest_phase_us * 1000
              : launch_ns;
  timed.window_end_ns = timed.window_start_ns + seconds * rt::kNsPerSecond;
  timed.loop_phase_us =
      aligned ? (cyclictest_phase_us + options.phase_us) % options.period_us : -1;
  if (!ct.start(argv, ct_log, ct_log, error)) {
    run.cyclictest_problem = error;
  }
  switch (options.loop) {
    case LoopKind::kTarget:
      run.loop = run_target_loop(timed, options.urdf);
      break;
    case LoopKind::kReference:
      run.loop = run_reference_loop(timed);
      break;
    case LoopKind::kProcesses:
    case LoopKind::kSim:
      if (!options.external_loop) throw std::logic_error("an imp-target loop needs external_loop");
      run.loop = options.external_loop(timed);
      break;
  }
  if (ct.pid() > 0) {
    if (!ct.wait_for(15.0)) {
      ct.stop();
      run.cyclictest_problem = "cyclictest did not finish 15 s after its duration; stopped";
    } else if (ct.exit_code() != 0) {
      run.cyclictest_problem = "cyclictest exited with status " + std::to_string(ct.exit_code()) +
                               ": " + read_file(ct_log);
    } else {
      try {
        run.cyclictest = parse_cyclictest_histogram(read_file(hist_path));
        run.cyclictest_ran = true;
      } catch (const std::exception& e) {
        run.cyclictest_problem = std::string(e.what()) + " (" + hist_path + ")";
      }
    }
  }
  if (run.cyclictest_ran && run.cyclictest.p99_us > 0.0) {
    run.p99_ratio = run.loop.wake.p99_us / run.cyclictest.p99_us;
  }
  if (!temp) {
    // Histograms side by side, then the PNG.
    const std::string csv = work + "/latency_histogram.csv";
    std::ofstream f(csv);
    if (!f) throw std::runtime_error("cannot write " + csv);
    f << "latency_us,loop_wake,cyclictest_wake,loop_compute\n";
    const std::size_t n = static_cast<std::size_t>(options.histogram_max_us) + 1;
    auto c = [](const std::vector<std::uint64_t>& h, std::size_t i) -> std::uint64_t {
      return i < h.size() ? h[i] : 0;
    };
    std::size_t last = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (c(run.loop.wake.histogram, i) || c(run.cyclictest.histogram, i) ||
          c(run.loop.compute.histogram, i)) {
        last = i;
      }
    }
    for (std::size_t i = 0; i <= last; ++i) {
      f << i << ',' << c(run.loop.wake.histogram, i) << ',' << c(run.cyclictest.histogram, i)
        << ',' << c(run.loop.compute.histogram, i) << '\n';
    }
    f.close();
    run.files = {csv, hist_path, ct_log};
    report::write_text_file(work + "/results.json", latency_json(run, options).dump());
    run.files.push_back(work + "/results.json");
    std::string tried;
    const std::string py = report::find_python_with_matplotlib({}, tried);
    if (py.empty()) {
      run.plot_message = "no PNG: no python3 with matplotlib (tried " + tried +
                         "); apt-get install python3-matplotlib";
    } else {
      const std::string png = work + "/latency_histogram.png";
      const int rc = report::run_script(py, report::script_path("plot_latency.py"),
                                        {"--csv", csv, "--out", png, "--label",
                                         options.loop == LoopKind::kReference ? "reference loop"
                                         : options.loop == LoopKind::kTarget  ? "target loop"
                                                                              : "imp-target process"},
                                        work + "/plots.log");
      if (rc == 0) {
        run.files.push_back(png);
      } else {
        run.plot_message = "plot_latency.py failed (see " + work + "/plots.log)";
      }
    }
  } else {
    std::error_code ec;
    fs::remove_all(work, ec);
  }
  return run;
}

std::string format_latency(const LatencyRun& run, const LatencyOptions& options) {
  std::string out;
  char b[512];
  std::string where =
      options.cpu >= 0 ? "both on CPU " + std::to_string(options.cpu) : std::string("not pinned");
  where += options.phase_us >= 0
               ? ", the loop's ticks " + std::to_string(options.phase_us) + " µs after cyclictest's"
               : ", ticks not aligned";
  std::snprintf(b, sizeof b,
                "wake-up latency, %.0f s at %lld µs period, SCHED_FIFO priority %d, %s, run at "
                "the same time\n\n",
                options.seconds, static_cast<long long>(options.period_us), options.priority,
                where.c_str());
  out += b;
  std::snprintf(b, sizeof b, "%-34s %9s %9s %9s %9s %9s\n", "[µs]", "p50", "p99", "p99.9", "max",
                "samples");
  out += b;
  auto row = [&](const char* name, const LatencyStats& s) {
    std::snprintf(b, sizeof b, "%-34s %9s %9s %9s %9s %9llu\n", name, fmt_us(s.p50_us).c_str(),
                  fmt_us(s.p99_us).c_str(), fmt_us(s.p999_us).c_str(), fmt_us(s.max_us).c_str(),
                  static_cast<unsigned long long>(s.count));
    out += b;
  };
  const char* wake_name = options.loop == LoopKind::kReference ? "reference loop: wake-up"
                          : options.loop == LoopKind::kTarget  ? "target loop: wake-up"
                                                               : "imp-target process: wake-up";
  row(wake_name, run.loop.wake);
  if (run.cyclictest_ran) {
    row("cyclictest: wake-up", run.cyclictest);
    std::snprintf(b, sizeof b, "%-34s %9.2f %9.2f %9.2f %9.2f\n", "ratio loop / cyclictest",
                  run.cyclictest.p50_us > 0 ? run.loop.wake.p50_us / run.cyclictest.p50_us : 0.0,
                  run.p99_ratio,
                  run.cyclictest.p999_us > 0 ? run.loop.wake.p999_us / run.cyclictest.p999_us : 0.0,
                  run.cyclictest.max_us > 0 ? run.loop.wake.max_us / run.cyclictest.max_us : 0.0);
    out += b;
  } else {
    out += "cyclictest: did not run — " + run.cyclictest_problem + "\n";
  }
  row(options.loop == LoopKind::kReference ? "reference loop: compute" : "target: compute (tick)",
      run.loop.compute);
  if (run.loop.capture_to_use) {
    const LatencyStats& c = *run.loop.capture_to_use;
    std::snprintf(b, sizeof b, "%-34s %9.1f %9.1f %9.1f %9.1f %9llu\n", "capture to use [ms]",
                  1e-3 * c.p50_us, 1e-3 * c.p99_us, 1e-3 * c.p999_us, 1e-3 * c.max_us,
                  static_cast<unsigned long long>(c.count));
    out += b;
  }
  if (!run.loop.chain.empty()) {
    out += "\nwhere capture to use went (the processes' own figures):\n" + run.loop.chain;
  }
  out += "\nloop measured: " + run.loop.label + "\n";
  std::snprintf(b, sizeof b, "missed deadlines (ticks > 1 period late, skipped): %llu\n",
                static_cast<unsigned long long>(run.loop.missed_deadlines));
  out += b;
  if (!run.loop.notes.empty()) out += "notes: " + run.loop.notes + "\n";
  if (run.cyclictest_ran) {
    std::snprintf(b, sizeof b, "goal (DESIGN §9): loop p99 within 1.2× of cyclictest's: %s (%.2f×)\n",
                  run.p99_ratio <= 1.2 ? "PASS" : "FAIL", run.p99_ratio);
    out += b;
    if (run.p99_ratio > 1.2)
      out += "  where the extra delay goes: tools/report/wakeup_trace.py (docs/latency.md)\n";
  }
  if (run.loop.capture_to_use && run.loop.capture_to_use->count > 0) {
    const double p99_ms = 1e-3 * run.loop.capture_to_use->p99_us;
    std::snprintf(b, sizeof b, "goal (DESIGN §9): capture→use p99 ≤ 45 ms: %s (%.1f ms)\n",
                  p99_ms <= 45.0 ? "PASS" : "FAIL", p99_ms);
    out += b;
  }
  for (const std::string& f : run.files) out += "wrote " + f + "\n";
  if (!run.plot_message.empty()) out += run.plot_message + "\n";
  return out;
}

Json latency_json(const LatencyRun& run, const LatencyOptions& options) {
  Json j = Json::object();
  j.set("schema", "imp-latency/1");
  j.set("seconds", options.seconds);
  j.set("period_us", static_cast<double>(options.period_us));
  j.set("priority", options.priority);
  j.set("cpu", options.cpu);
  j.set("phase_us", static_cast<double>(options.phase_us));
  j.set("loop_label", run.loop.label);
  j.set("loop_wake", stats_json(run.loop.wake));
  j.set("loop_compute", stats_json(run.loop.compute));
  j.set("loop_missed_deadlines", run.loop.missed_deadlines);
  j.set("loop_notes", run.loop.notes);
  j.set("cyclictest_wake", run.cyclictest_ran ? stats_json(run.cyclictest) : Json());
  j.set("cyclictest_problem", run.cyclictest_problem.empty() ? Json() : Json(run.cyclictest_problem));
  j.set("p99_ratio", run.cyclictest_ran ? Json(run.p99_ratio) : Json());
  j.set("p99_within_1_2x", run.cyclictest_ran ? Json(run.p99_ratio <= 1.2) : Json());
  j.set("capture_to_use", run.loop.capture_to_use ? stats_json(*run.loop.capture_to_use) : Json());
  j.set("capture_to_use_chain", run.loop.chain.empty() ? Json() : Json(run.loop.chain));
  return j;
}

}  // namespace imp::eval
