// imp host — the host pipeline on a frame source, writing the snapshots to a file (until the DDS
// publisher exists): segmentation → point cloud → FEM tracking → patch / DEM → snapshot.
//
//   imp host --source sim:tools/scenarios/default.toml --out snapshots.bin --seconds 10
//   imp host --source recording:rec/ --config host.toml --out snapshots.bin --overlapped
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "host/camera/recording.hpp"
#include "host/pipeline/overlapped_pipeline.hpp"
#include "host/pipeline/pipeline.hpp"
#include "host/pipeline/snapshot_file.hpp"
#include "host/snapshot/snapshot_builder.hpp"
#include "tools/imp/command.hpp"
#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::cli {
namespace {

constexpr const char* kHelp =
    "usage: imp host --source recording:DIR | sim:SCENARIO [--config FILE] [--out FILE]\n"
    "                [--seconds N] [--overlapped] [--timing FILE] [--quiet]\n"
    "\n"
    "Runs the host pipeline (segmentation, point cloud, FEM tracking, surface patch and DEM,\n"
    "compact snapshots) on a frame source and writes the session's topology and every\n"
    "snapshot to a file (format: docs/host.md).\n"
    "\n"
    "options:\n"
    "  --source recording:DIR  a recorded sequence (docs/recordings.md)\n"
    "  --source sim:SCENARIO   the simulator in this process on its virtual clock (a scenario\n"
    "                          TOML, docs/scenarios.md); the arm is held by gravity\n"
    "                          compensation. Deterministic in the default synchronous mode.\n"
    "  --config FILE           pipeline configuration TOML: tables [segmentation],\n"
    "                          [point_cloud], [object], [tracker], [patch], [pipeline]\n"
    "                          (docs/host.md); default: built-in defaults\n"
    "  --out FILE              snapshot file to write (default snapshots.bin)\n"
    "  --seconds N             stop after N s of capture time (default: the whole recording,\n"
    "                          or the scenario's run.duration_s)\n"
    "  --overlapped            run the stages on two threads (frame k+1 segmented while frame\n"
    "                          k is tracked) instead of one after the other\n"
    "  --timing FILE           per-frame CSV: stage times [ms], quality, status\n"
    "  --quiet                 no progress line\n"
    "  -h, --help              this text\n";

struct Options {
  std::string source_kind;
  std::string source_path;
  std::string config;
  std::string out = "snapshots.bin";
  double seconds = -1.0;
  bool overlapped = false;
  std::string timing;
  bool quiet = false;
};

[[noreturn]] void usage_error(const std::string& what) {
  throw std::invalid_argument(what + " (imp host --help lists the options)");
}

Options parse(int argc, char** argv, bool& help) {
  Options o;
  help = false;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      help = true;
      return o;
    }
    std::string value;
    bool inline_value = false;
    if (const auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_value = true;
    }
    auto take = [&]() -> std::string {
      if (inline_value) return value;
      if (i + 1 >= argc) usage_error(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--source") {
      const std::string s = take();
      const auto colon = s.find(':');
      if (colon == std::string::npos || colon + 1 == s.size()) {
        usage_error("--source: '" + s + "' is not recording:DIR or sim:SCENARIO");
      }
      o.source_kind = s.substr(0, colon);
      o.source_path = s.substr(colon + 1);
      if (o.source_kind != "recording" && o.source_kind != "sim") {
        usage_error("--source: unknown kind '" + o.source_kind + "' (recording or sim)");
      }
    } else if (arg == "--config") {
      o.config = take();
    } else if (arg == "--out") {
      o.out = take();
    } else if (arg == "--seconds") {
      const std::string s = take();
      std::size_t used = 0;
      try {
        o.seconds = std::stod(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != s.size() || !std::isfinite(o.seconds) || !(o.seconds > 0.0)) {
        usage_error("--seconds: '" + s + "' is not a positive number");
      }
    } else if (arg == "--overlapped") {
      if (inline_value) usage_error("--overlapped takes no value");
      o.overlapped = true;
    } else if (arg == "--timing") {
      o.timing = take();
    } else if (arg == "--quiet") {
      o.quiet = true;
    } else {
      usage_error("unknown option '" + arg + "'");
    }
  }
  if (o.source_kind.empty()) usage_error("--source is required");
  if (o.out.empty()) usage_error("--out: empty file name");
  return o;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// Collects the pipeline's outputs: the file, the timing CSV, statistics, the progress line.
class Recorder {
 public:
  Recorder(const Options& o, std::int64_t seconds_limit_ns)
      : writer_(o.out), quiet_(o.quiet), limit_ns_(seconds_limit_ns) {
    if (!o.timing.empty()) {
      timing_.open(o.timing);
      if (!timing_) throw std::runtime_error("--timing: cannot open '" + o.timing + "' for writing");
      timing_ << "frame,capture_time_ns,segmentation_ms,point_cloud_ms,tracking_ms,patch_ms,"
                 "snapshot_ms,total_ms,cpu_ms,visible_fraction,residual_mm,tracking,snapshot,error\n";
    }
  }

  void on_output(const host::PipelineOutput& out) {
    if (first_capture_ns_ < 0) first_capture_ns_ = out.capture_time_ns;
    if (out.topology != nullptr) writer_.write_topology(*out.topology);
    if (out.snapshot != nullptr) writer_.write_snapshot(*out.snapshot);
    const auto& t = out.times;
    for (int k = 0; k < 7; ++k) {
      const double v = k == 0 ? t.segmentation_s : k == 1 ? t.point_cloud_s : k == 2 ? t.tracking_s
                     : k == 3 ? t.patch_s : k == 4 ? t.snapshot_s : k == 5 ? t.total_s()
                     : t.front_cpu_s + t.back_cpu_s;
      stage_ms_[static_cast<std::size_t>(k)].push_back(v * 1e3);
    }
    if (timing_.is_open()) {
      std::string error = out.error;
      std::replace(error.begin(), error.end(), ',', ';');
      std::replace(error.begin(), error.end(), '\n', ' ');
      char line[512];
      std::snprintf(line, sizeof line, "%llu,%lld,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.*s,%d,",
                    static_cast<unsigned long long>(out.frame_sequence),
                    static_cast<long long>(out.capture_time_ns), t.segmentation_s * 1e3,
                    t.point_cloud_s * 1e3, t.tracking_s * 1e3, t.patch_s * 1e3,
                    t.snapshot_s * 1e3, t.total_s() * 1e3,
                    (t.front_cpu_s + t.back_cpu_s) * 1e3, out.quality.visible_fraction,
                    out.quality.residual_m * 1e3,
                    static_cast<int>(host::to_string(out.tracking).size()),
                    host::to_string(out.tracking).data(), out.snapshot != nullptr ? 1 : 0);
      timing_ << line << error << '\n';
    }
    ++frames_;
    if (!out.error.empty()) last_error_ = out.error;
    const auto now = std::chrono::steady_clock::now();
    if (!quiet_ && now - last_progress_ > std::chrono::milliseconds(500)) {
      last_progress_ = now;
      std::fprintf(stderr,
                   "\rimp host: %llu frames (%.1f s), %llu snapshots, median total %.1f ms, "
                   "tracking %.1f ms   ",
                   static_cast<unsigned long long>(frames_),
                   static_cast<double>(out.capture_time_ns - first_capture_ns_) * 1e-9,
                   static_cast<unsigned long long>(writer_.snapshots()),
                   percentile(stage_ms_[5], 0.5), percentile(stage_ms_[2], 0.5));
    }
  }

  [[nodiscard]] bool past_limit(std::int64_t capture_ns) const {
    return limit_ns_ > 0 && first_capture_ns_ >= 0 && capture_ns - first_capture_ns_ >= limit_ns_;
  }

  void finish(const host::PipelineCounters& c) {
    writer_.close();
    if (timing_.is_open()) {
      timing_.flush();
      if (!timing_) throw std::runtime_error("--timing: write failed");
    }
    if (!quiet_) std::fputc('\n', stderr);
    static const char* names[7] = {"segmentation", "point cloud", "tracking", "patch/DEM",
                                   "snapshot", "total", "CPU total"};
    std::fprintf(stderr, "imp host: %llu frames, %llu snapshots (%llu bytes) written\n",
                 static_cast<unsigned long long>(frames_),
                 static_cast<unsigned long long>(writer_.snapshots()),
                 static_cast<unsigned long long>(writer_.bytes()));
    std::fprintf(stderr, "  stage          median ms   p99 ms\n");
    for (std::size_t k = 0; k < 7; ++k) {
      std::fprintf(stderr, "  %-13s %9.2f %9.2f\n", names[k], percentile(stage_ms_[k], 0.5),
                   percentile(stage_ms_[k], 0.99));
    }
    std::fprintf(stderr,
                 "  counters: rejected %llu, segmentation lost %llu, no data %llu, tracking lost "
                 "%llu, selection failed %llu, patch failed %llu, codec failed %llu, sessions "
                 "%llu\n",
                 static_cast<unsigned long long>(c.rejected_frames),
                 static_cast<unsigned long long>(c.segmentation_lost),
                 static_cast<unsigned long long>(c.tracking_no_data),
                 static_cast<unsigned long long>(c.tracking_lost),
                 static_cast<unsigned long long>(c.selection_failed),
                 static_cast<unsigned long long>(c.patch_failed),
                 static_cast<unsigned long long>(c.codec_failed),
                 static_cast<unsigned long long>(c.sessions));
    if (!last_error_.empty()) std::fprintf(stderr, "  last problem: %s\n", last_error_.c_str());
  }

  [[nodiscard]] std::uint64_t snapshots() const { return writer_.snapshots(); }

 private:
  host::SnapshotFileWriter writer_;
  std::ofstream timing_;
  bool quiet_;
  std::int64_t limit_ns_;
  std::int64_t first_capture_ns_ = -1;
  std::uint64_t frames_ = 0;
  std::array<std::vector<double>, 7> stage_ms_;
  std::string last_error_;
  std::chrono::steady_clock::time_point last_progress_{};
};

int run_host(int argc, char** argv) {
  bool help = false;
  const Options o = parse(argc, argv, help);
  if (help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const host::PipelineConfig config =
      o.config.empty() ? host::PipelineConfig{} : host::load_pipeline_config(o.config);

  if (o.source_kind == "sim") {
    const sim::Scenario scenario = sim::load_scenario(o.source_path);
    const double seconds = o.seconds > 0.0 ? o.seconds : scenario.run.duration_s;
    sim::Simulation simulation(scenario);
    const auto& g = scenario.physics.gravity_m_s2;
    auto hold = std::make_shared<sim::GravityCompensation>(
        sim::resolved_urdf_path(scenario.robot), Eigen::Vector3d(g[0], g[1], g[2]));
    auto gq = std::make_shared<std::vector<double>>(hold->joint_count());
    simulation.set_torque_source([hold, gq](const sim::World& w, std::span<double> tau) {
      hold->torques(w.joint_positions(), *gq);
      for (std::size_t j = 0; j < tau.size() && j < gq->size(); ++j) tau[j] += (*gq)[j];
    });
    // Publish times on the simulation's virtual clock, like the capture times.
    host::Pipeline pipeline(config, [&simulation] { return simulation.now_ns(); });
    Recorder recorder(o, 0);
    struct Sink final : sim::FrameSink {
      host::Pipeline* pipeline = nullptr;
      host::OverlappedPipeline* overlapped = nullptr;
      Recorder* recorder = nullptr;
      void on_frame(const host::RgbdFrame& frame, const sim::FrameGroundTruth&) override {
        if (overlapped != nullptr) {
          (void)overlapped->submit(frame);
        } else {
          recorder->on_output(pipeline->process(frame));
        }
      }
    } sink;
    sink.pipeline = &pipeline;
    sink.recorder = &recorder;
    std::unique_ptr<host::OverlappedPipeline> overlapped;
    if (o.overlapped) {
      overlapped = std::make_unique<host::OverlappedPipeline>(
          pipeline, [&recorder](const host::PipelineOutput& out) { recorder.on_output(out); });
      sink.overlapped = overlapped.get();
    }
    simulation.add_frame_sink(sink);
    simulation.run_until_ns(std::llround(seconds * 1e9));
    if (overlapped) overlapped->stop();
    recorder.finish(pipeline.counters());
    return recorder.snapshots() > 0 ? 0 : 1;
  }

  // A recording: publish times = the first frame's capture time + elapsed monotonic time.
  host::RecordedSequenceSource source(o.source_path);
  std::int64_t base_capture = 0;
  std::int64_t base_mono = 0;
  bool based = false;
  host::Pipeline pipeline(config, [&] {
    return base_capture + (host::monotonic_now_ns() - base_mono);
  });
  Recorder recorder(o, o.seconds > 0.0 ? std::llround(o.seconds * 1e9) : 0);
  std::unique_ptr<host::OverlappedPipeline> overlapped;
  if (o.overlapped) {
    overlapped = std::make_unique<host::OverlappedPipeline>(
        pipeline, [&recorder](const host::PipelineOutput& out) { recorder.on_output(out); });
  }
  host::RgbdFrame frame;
  while (true) {
    const host::FrameStatus status = source.next(frame);
    if (status == host::FrameStatus::kEnd) break;
    if (status == host::FrameStatus::kError) {
      std::fprintf(stderr, "imp host: %s\n", source.error().c_str());
      continue;
    }
    if (!based) {
      base_capture = frame.capture_time_ns;
      base_mono = host::monotonic_now_ns();
      based = true;
    }
    if (o.seconds > 0.0 && frame.capture_time_ns - base_capture >= std::llround(o.seconds * 1e9)) {
      break;
    }
    if (overlapped) {
      (void)overlapped->submit(frame);
    } else {
      recorder.on_output(pipeline.process(frame));
    }
  }
  if (overlapped) overlapped->stop();
  recorder.finish(pipeline.counters());
  return recorder.snapshots() > 0 ? 0 : 1;
}

const Registrar kRegistrar{Command{"host",
                                   "host pipeline on a recording or the simulator: "
                                   "segmentation → FEM tracking → DEM → snapshots file",
                                   &run_host}};

}  // namespace
}  // namespace imp::cli
