// imp host — the host pipeline on a frame source: segmentation → point cloud → FEM tracking →
// patch / DEM → snapshot, written to a file and/or published to imp-target over DDS.
//
//   imp host --source sim:tools/scenarios/default.toml --out snapshots.bin --seconds 10
//   imp host --source recording:rec/ --config host.toml --out snapshots.bin --overlapped
//   imp host --source sim:tools/scenarios/default.toml --publish --seconds 30
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "host/camera/recording.hpp"
#include "host/pipeline/overlapped_pipeline.hpp"
#include "host/pipeline/pipeline.hpp"
#include "host/pipeline/snapshot_file.hpp"
#include "host/snapshot/snapshot_builder.hpp"
#if IMP_HAVE_DDS
#include "host/camera/dds_camera.hpp"
#include "host/publish/host_publisher.hpp"
#include "shared/auth/hmac.hpp"
#endif
#include "shared/rt/clock.hpp"
#include "shared/rt/recent_samples.hpp"
#include "tools/imp/command.hpp"
#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::cli {
namespace {

constexpr const char* kHelp =
    "usage: imp host --source recording:DIR | sim:SCENARIO | dds [--config FILE] [--out FILE]\n"
    "                [--publish [--key FILE]] [--seconds N] [--overlapped] [--timing FILE]\n"
    "                [--quiet]\n"
    "\n"
    "Runs the host pipeline (segmentation, point cloud, FEM tracking, surface patch and DEM,\n"
    "compact snapshots) on a frame source and writes the session's topology and every\n"
    "snapshot to a file (format: docs/host.md), or publishes them to imp-target over DDS.\n"
    "\n"
    "options:\n"
    "  --source recording:DIR  a recorded sequence (docs/recordings.md)\n"
    "  --source sim:SCENARIO   the simulator in this process on its virtual clock (a scenario\n"
    "                          TOML, docs/scenarios.md); the arm is held by gravity\n"
    "                          compensation. Deterministic in the default synchronous mode.\n"
    "  --source dds            live frames from `imp sim --publish-frames` over DDS\n"
    "                          (rt/imp/camera/frame), already stamped on the monotonic clock;\n"
    "                          the newest frame is taken each time, the run ends 3 s after the\n"
    "                          last frame (or at --seconds)\n"
    "  --config FILE           pipeline configuration TOML: tables [segmentation],\n"
    "                          [point_cloud], [object], [tracker], [patch], [pipeline]\n"
    "                          (docs/host.md); default: built-in defaults\n"
    "  --out FILE              snapshot file to write (default snapshots.bin; with --publish\n"
    "                          none unless given)\n"
    "  --publish               publish the topology and snapshots over DDS (rt/imp/...,\n"
    "                          docs/protocol.md) to imp-target with [input] source = \"dds\".\n"
    "                          Frames are then paced in real time and capture times taken on\n"
    "                          this machine's monotonic clock, so the target's snapshot ages\n"
    "                          are capture-to-use latencies. Cyclone configuration:\n"
    "                          CYCLONEDDS_URI, default the repository's loopback-only file.\n"
    "                          Each run is a new session (fresh session id)\n"
    "  --key FILE              with --publish: sign topology and snapshots with this HMAC key\n"
    "                          (docs/security.md)\n"
    "  --seconds N             stop after N s of capture time (default: the whole recording,\n"
    "                          or the scenario's run.duration_s)\n"
    "  --frame-timeout S       with --source dds: the run ends when no frame came for S s\n"
    "                          (default 3; a link outage longer than that ends it too)\n"
    "  --overlapped            run the stages on two threads (frame k+1 segmented while frame\n"
    "                          k is tracked) instead of one after the other; on --source dds\n"
    "                          a frame arriving while one waits replaces it (latest wins)\n"
    "  --timing FILE           per-frame CSV: stage times [ms], quality, status\n"
    "  --quiet                 no progress line\n"
    "  -h, --help              this text\n";

struct Options {
  std::string source_kind;
  std::string source_path;
  std::string config;
  std::string out = "snapshots.bin";
  bool out_given = false;
  bool publish = false;
  std::string key_file;
  double seconds = -1.0;
  double frame_timeout_s = 3.0;
  bool overlapped = false;
  std::string timing;
  bool quiet = false;
};

Options parse(int argc, char** argv, bool& help) {
  Options o;
  help = false;
  ArgReader args(argc, argv, "imp host");
  while (args.next()) {
    if (args.help()) {
      help = true;
      return o;
    }
    if (args.is("--source")) {
      const std::string s = args.value();
      const auto colon = s.find(':');
      if (s == "dds") {
        o.source_kind = "dds";
      } else if (colon == std::string::npos || colon + 1 == s.size()) {
        args.fail("--source: '" + s + "' is not recording:DIR, sim:SCENARIO or dds");
      } else {
        o.source_kind = s.substr(0, colon);
        o.source_path = s.substr(colon + 1);
        if (o.source_kind != "recording" && o.source_kind != "sim") {
          args.fail("--source: unknown kind '" + o.source_kind + "' (recording, sim or dds)");
        }
      }
    } else if (args.is("--config")) {
      o.config = args.value();
    } else if (args.is("--out")) {
      o.out = args.value();
      o.out_given = true;
    } else if (args.flag("--publish")) {
      o.publish = true;
    } else if (args.is("--key")) {
      o.key_file = args.value();
    } else if (args.is("--seconds")) {
      o.seconds = args.number(1e-3, 1e9);
    } else if (args.is("--frame-timeout")) {
      o.frame_timeout_s = args.number(0.1, 3600.0);
    } else if (args.flag("--overlapped")) {
      o.overlapped = true;
    } else if (args.is("--timing")) {
      o.timing = args.value();
    } else if (args.flag("--quiet")) {
      o.quiet = true;
    } else {
      args.unknown();
    }
  }
  if (o.source_kind.empty()) args.fail("--source is required");
  if (o.out.empty()) args.fail("--out: empty file name");
  if (!o.key_file.empty() && !o.publish) args.fail("--key needs --publish");
#if !IMP_HAVE_DDS
  if (o.publish) args.fail("--publish: this imp was built without DDS (IMP_WITH_DDS=OFF)");
  if (o.source_kind == "dds") args.fail("--source dds: this imp was built without DDS");
#endif
  if (o.publish && !o.out_given) o.out.clear();
  return o;
}

/// Collects the pipeline's outputs: the file, the timing CSV, statistics, the progress line.
class Recorder {
 public:
  Recorder(const Options& o, std::int64_t seconds_limit_ns)
      : quiet_(o.quiet), limit_ns_(seconds_limit_ns) {
    if (!o.out.empty()) writer_ = std::make_unique<host::SnapshotFileWriter>(o.out);
#if IMP_HAVE_DDS
    if (o.publish) publisher_ = make_publisher(o);
#endif
    if (!o.timing.empty()) {
      timing_.open(o.timing);
      if (!timing_)
        throw std::runtime_error("--timing: cannot open '" + o.timing + "' for writing");
      timing_
          << "frame,capture_time_ns,segmentation_ms,point_cloud_ms,tracking_ms,patch_ms,"
             "snapshot_ms,total_ms,cpu_ms,visible_fraction,residual_mm,tracking,snapshot,error\n";
    }
  }

  /// The tool's position from the newest ControllerStatus, when one arrived within the last
  /// 0.25 s (host clock) and holds a finite point within 10 m of the base; otherwise none.
  [[nodiscard]] std::optional<Eigen::Vector3d> tool_position() {
#if IMP_HAVE_DDS
    if (publisher_ && publisher_->take_status(status_)) {
      have_status_ = true;
      status_taken_ns_ = host::monotonic_now_ns();
    }
    if (!have_status_ || host::monotonic_now_ns() - status_taken_ns_ > 250'000'000) return {};
    const Eigen::Vector3d p(status_.measured_position_m[0], status_.measured_position_m[1],
                            status_.measured_position_m[2]);
    if (!p.allFinite() || p.norm() > 10.0) return {};
    return p;
#else
    return {};
#endif
  }

  void on_output(const host::PipelineOutput& out) {
    if (first_capture_ns_ < 0) first_capture_ns_ = out.capture_time_ns;
    if (writer_ && out.topology != nullptr) writer_->write_topology(*out.topology);
    if (writer_ && out.snapshot != nullptr) writer_->write_snapshot(*out.snapshot);
#if IMP_HAVE_DDS
    if (publisher_ && out.topology != nullptr) (void)publisher_->publish_topology(*out.topology);
    if (publisher_ && out.snapshot != nullptr) (void)publisher_->publish_snapshot(*out.snapshot);
#endif
    if (out.snapshot != nullptr) {
      ++snapshots_;
      vertices_ = out.snapshot->header.vertex_count;
    }
    const auto& t = out.times;
    for (int k = 0; k < 7; ++k) {
      const double v = k == 0   ? t.segmentation_s
                       : k == 1 ? t.point_cloud_s
                       : k == 2 ? t.tracking_s
                       : k == 3 ? t.patch_s
                       : k == 4 ? t.snapshot_s
                       : k == 5 ? t.total_s()
                                : t.front_cpu_s + t.back_cpu_s;
      stage_ms_[static_cast<std::size_t>(k)].add(v * 1e3);
    }
    if (timing_.is_open()) {
      std::string error = out.error;
      std::replace(error.begin(), error.end(), ',', ';');
      std::replace(error.begin(), error.end(), '\n', ' ');
      char line[512];
      std::snprintf(
          line, sizeof line, "%llu,%lld,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.*s,%d,",
          static_cast<unsigned long long>(out.frame_sequence),
          static_cast<long long>(out.capture_time_ns), t.segmentation_s * 1e3,
          t.point_cloud_s * 1e3, t.tracking_s * 1e3, t.patch_s * 1e3, t.snapshot_s * 1e3,
          t.total_s() * 1e3, (t.front_cpu_s + t.back_cpu_s) * 1e3, out.quality.visible_fraction,
          out.quality.residual_m * 1e3, static_cast<int>(host::to_string(out.tracking).size()),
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
                   static_cast<unsigned long long>(snapshots_), stage_ms_[5].quantile(0.5),
                   stage_ms_[2].quantile(0.5));
    }
  }

  [[nodiscard]] bool past_limit(std::int64_t capture_ns) const {
    return limit_ns_ > 0 && first_capture_ns_ >= 0 && capture_ns - first_capture_ns_ >= limit_ns_;
  }

  void finish(const host::PipelineCounters& c) {
    if (writer_) writer_->close();
    if (timing_.is_open()) {
      timing_.flush();
      if (!timing_) throw std::runtime_error("--timing: write failed");
    }
    if (!quiet_) std::fputc('\n', stderr);
    static const char* names[7] = {"segmentation", "point cloud", "tracking", "patch/DEM",
                                   "snapshot",     "total",       "CPU total"};
    if (writer_) {
      std::fprintf(stderr, "imp host: %llu frames, %llu snapshots (%llu bytes) written\n",
                   static_cast<unsigned long long>(frames_),
                   static_cast<unsigned long long>(writer_->snapshots()),
                   static_cast<unsigned long long>(writer_->bytes()));
    } else {
      std::fprintf(stderr, "imp host: %llu frames, %llu snapshots\n",
                   static_cast<unsigned long long>(frames_),
                   static_cast<unsigned long long>(snapshots_));
    }
#if IMP_HAVE_DDS
    if (publisher_) report_target();
#endif
    std::fprintf(stderr, "  stage          median ms   p99 ms\n");
    for (std::size_t k = 0; k < 7; ++k) {
      std::fprintf(stderr, "  %-13s %9.2f %9.2f\n", names[k], stage_ms_[k].quantile(0.5),
                   stage_ms_[k].quantile(0.99));
    }
    std::fprintf(stderr,
                 "  counters: rejected %llu, segmentation lost %llu, no data %llu, tracking lost "
                 "%llu, selection failed %llu, patch failed %llu, codec failed %llu, sessions "
                 "%llu; %llu frames kept clear of the tool (%llu points dropped)\n",
                 static_cast<unsigned long long>(c.rejected_frames),
                 static_cast<unsigned long long>(c.segmentation_lost),
                 static_cast<unsigned long long>(c.tracking_no_data),
                 static_cast<unsigned long long>(c.tracking_lost),
                 static_cast<unsigned long long>(c.selection_failed),
                 static_cast<unsigned long long>(c.patch_failed),
                 static_cast<unsigned long long>(c.codec_failed),
                 static_cast<unsigned long long>(c.sessions),
                 static_cast<unsigned long long>(c.frames_with_tool),
                 static_cast<unsigned long long>(c.points_near_tool));
    if (!last_error_.empty()) std::fprintf(stderr, "  last problem: %s\n", last_error_.c_str());
  }

  [[nodiscard]] std::uint64_t snapshots() const {
    return snapshots_;
  }

 private:
#if IMP_HAVE_DDS
  static std::unique_ptr<host::HostPublisher> make_publisher(const Options& o) {
    if (std::getenv("CYCLONEDDS_URI") == nullptr) {
      const std::string uri =
          std::string("file://") + IMP_CLI_SOURCE_DIR + "/protocol/dds/cyclonedds-loopback.xml";
      ::setenv("CYCLONEDDS_URI", uri.c_str(), 0);
    }
    host::PublisherConfig pc;
    if (!o.key_file.empty()) {
      std::string error;
      pc.key = auth::load_key_file(o.key_file, &error);
      if (!pc.key) throw std::invalid_argument("--key: " + error);
    }
    auto pub = std::make_unique<host::HostPublisher>(std::move(pc));
    if (!o.quiet)
      std::fprintf(stderr, "imp host: publishing over DDS (CYCLONEDDS_URI %s)\n",
                   std::getenv("CYCLONEDDS_URI"));
    if (!pub->wait_for_target(2'000'000'000) && !o.quiet) {
      std::fprintf(stderr, "imp host: no imp-target matched within 2 s; publishing anyway\n");
    }
    return pub;
  }

  void report_target() {
    std::fprintf(stderr, "  published %llu snapshots, %llu publish errors\n",
                 static_cast<unsigned long long>(publisher_->snapshots_published()),
                 static_cast<unsigned long long>(publisher_->publish_errors()));
    const std::size_t wire = proto::snapshot::wire_size(vertices_);
    std::fprintf(stderr,
                 "  snapshot wire size: %zu bytes for %u vertices (%zu bytes per vertex + %zu "
                 "header)\n",
                 wire, vertices_, sizeof(proto::snapshot::QuantizedVertex),
                 wire - vertices_ * sizeof(proto::snapshot::QuantizedVertex));
    if (publisher_->take_status(status_)) have_status_ = true;
    if (have_status_) {
      std::fprintf(stderr, "  target: tick %llu, mode %u, snapshot age %.1f ms\n",
                   static_cast<unsigned long long>(status_.tick),
                   static_cast<unsigned>(status_.mode),
                   static_cast<double>(status_.snapshot_age_ns) * 1e-6);
    } else {
      std::fprintf(stderr, "  target: no ControllerStatus received\n");
    }
  }
  std::unique_ptr<host::HostPublisher> publisher_;
  proto::dds::ControllerStatus status_{};  ///< the newest one taken
  bool have_status_ = false;
  std::int64_t status_taken_ns_ = 0;
#endif
  std::unique_ptr<host::SnapshotFileWriter> writer_;
  std::uint64_t snapshots_ = 0;
  std::uint32_t vertices_ = 0;
  std::ofstream timing_;
  bool quiet_;
  std::int64_t limit_ns_;
  std::int64_t first_capture_ns_ = -1;
  std::uint64_t frames_ = 0;
  std::array<rt::RecentSamples, 7> stage_ms_;  // the last 65 536 frames per stage
  std::string last_error_;
  std::chrono::steady_clock::time_point last_progress_{};
};

/// With --publish, frames are handled in real time: frame k waits until its capture time relative
/// to the first frame has passed, and is re-stamped on this machine's monotonic clock (the clock
/// imp-target measures snapshot age with on the same PC). A frame that is already late (the
/// simulator and the pipeline together slower than the camera) is stamped when it became
/// available, so the snapshot's age on the target stays the true capture-to-use time and the
/// frame rate drops instead.
class Pacer {
 public:
  explicit Pacer(bool on) : on_(on) {}
  [[nodiscard]] bool on() const { return on_; }
  /// The monotonic capture time of a frame captured at `capture_ns` on the source's clock.
  std::int64_t restamp(std::int64_t capture_ns) {
    const std::int64_t now = rt::monotonic_ns();
    if (first_ns_ < 0) {
      first_ns_ = capture_ns;
      base_ns_ = now;
    }
    ++frames_;
    const std::int64_t due = base_ns_ + (capture_ns - first_ns_);
    if (due > now) {
      rt::sleep_until_ns(due);
      return last_ns_ = due;
    }
    ++late_;
    return last_ns_ = now;
  }
  /// One line for the end of the run (nothing when pacing is off).
  void report() const {
    if (!on_ || frames_ < 2) return;
    std::fprintf(stderr, "  real time: %.1f frames/s handled, %llu of %llu frames late\n",
                 static_cast<double>(frames_ - 1) * 1e9 / static_cast<double>(last_ns_ - base_ns_),
                 static_cast<unsigned long long>(late_), static_cast<unsigned long long>(frames_));
  }

 private:
  bool on_;
  std::int64_t first_ns_ = -1;
  std::int64_t base_ns_ = 0;
  std::uint64_t late_ = 0;
  std::uint64_t frames_ = 0;
  std::int64_t last_ns_ = 0;
};

int run_host(int argc, char** argv) {
  bool help = false;
  const Options o = parse(argc, argv, help);
  if (help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  host::PipelineConfig config =
      o.config.empty() ? host::PipelineConfig{} : host::load_pipeline_config(o.config);
  // A published run is a new host session for the target (it re-initialises on the new id):
  // a fresh id, whatever [pipeline] session_id says (that key is for reproducible files).
  if (o.publish) config.pipeline.session_id = 0;

  if (o.source_kind == "sim") {
    const sim::Scenario scenario = sim::load_scenario(o.source_path);
    const double seconds = o.seconds > 0.0 ? o.seconds : scenario.run.duration_s;
    sim::Simulation simulation(scenario);
    const auto& g = scenario.physics.gravity_m_s2;
    auto hold = std::make_shared<sim::GravityCompensation>(sim::resolved_urdf_path(scenario.robot),
                                                           Eigen::Vector3d(g[0], g[1], g[2]));
    auto gq = std::make_shared<std::vector<double>>(hold->joint_count());
    simulation.set_torque_source([hold, gq](const sim::World& w, std::span<double> tau) {
      hold->torques(w.joint_positions(), *gq);
      for (std::size_t j = 0; j < tau.size() && j < gq->size(); ++j)
        tau[j] += (*gq)[j];
    });
    // Publish times on the simulation's virtual clock, like the capture times; when publishing,
    // both on the monotonic clock (real-time pacing).
    Pacer pacer(o.publish);
    host::Pipeline pipeline(
        config, pacer.on() ? host::Pipeline::Clock{}
                           : host::Pipeline::Clock([&simulation] { return simulation.now_ns(); }));
    Recorder recorder(o, 0);
    struct Sink final : sim::FrameSink {
      host::Pipeline* pipeline = nullptr;
      host::OverlappedPipeline* overlapped = nullptr;
      Recorder* recorder = nullptr;
      Pacer* pacer = nullptr;
      host::RgbdFrame restamped;
      void on_frame(const host::RgbdFrame& frame, const sim::FrameGroundTruth&) override {
        const host::RgbdFrame* f = &frame;
        if (pacer->on()) {
          restamped = frame;
          restamped.capture_time_ns = pacer->restamp(frame.capture_time_ns);
          f = &restamped;
        }
        if (overlapped != nullptr) {
          (void)overlapped->submit(*f);
        } else {
          recorder->on_output(pipeline->process(*f));
        }
      }
    } sink;
    sink.pipeline = &pipeline;
    sink.recorder = &recorder;
    sink.pacer = &pacer;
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
    pacer.report();
    return recorder.snapshots() > 0 ? 0 : 1;
  }

  // A recording: publish times = the first frame's capture time + elapsed monotonic time; when
  // publishing, frames paced in real time and both times on the monotonic clock. Live DDS
  // frames: capture and publish times on the monotonic clock, no pacing (they come in real time).
  const bool live = o.source_kind == "dds";
  std::unique_ptr<host::FrameSource> source_owner;
#if IMP_HAVE_DDS
  host::DdsFrameSource* dds_source = nullptr;
  if (live) {
    if (std::getenv("CYCLONEDDS_URI") == nullptr) {
      const std::string uri =
          std::string("file://") + IMP_CLI_SOURCE_DIR + "/protocol/dds/cyclonedds-loopback.xml";
      ::setenv("CYCLONEDDS_URI", uri.c_str(), 0);
    }
    host::DdsFrameSourceOptions dds_options;
    dds_options.end_timeout_s = o.frame_timeout_s;
    auto d = std::make_unique<host::DdsFrameSource>(dds_options);
    dds_source = d.get();
    source_owner = std::move(d);
    if (!o.quiet) std::fprintf(stderr, "imp host: waiting for camera frames over DDS\n");
  }
#endif
  if (!live) source_owner = std::make_unique<host::RecordedSequenceSource>(o.source_path);
  host::FrameSource& source = *source_owner;
  std::int64_t base_capture = 0;
  std::int64_t base_mono = 0;
  bool based = false;
  Pacer pacer(o.publish && !live);
  host::Pipeline pipeline(config, pacer.on() || live ? host::Pipeline::Clock{}
                                                     : host::Pipeline::Clock([&] {
                                                         return base_capture +
                                                                (host::monotonic_now_ns() -
                                                                 base_mono);
                                                       }));
  Recorder recorder(o, o.seconds > 0.0 ? std::llround(o.seconds * 1e9) : 0);
  std::unique_ptr<host::OverlappedPipeline> overlapped;
  if (o.overlapped) {
    overlapped = std::make_unique<host::OverlappedPipeline>(
        pipeline, [&recorder](const host::PipelineOutput& out) { recorder.on_output(out); },
        /*drop_when_busy=*/live);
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
    if (pacer.on()) frame.capture_time_ns = pacer.restamp(frame.capture_time_ns);
    frame.tool_position_m = recorder.tool_position();
    if (overlapped) {
      (void)overlapped->submit(frame);
    } else {
      recorder.on_output(pipeline.process(frame));
    }
  }
  if (overlapped) overlapped->stop();
  recorder.finish(pipeline.counters());
  pacer.report();
#if IMP_HAVE_DDS
  if (dds_source != nullptr) {
    const host::DdsFrameSource::Counters& c = dds_source->counters();
    std::fprintf(stderr, "  camera over DDS: %llu frames taken, %llu not taken (newer arrived or lost), %llu rejected%s%s\n",
                 static_cast<unsigned long long>(c.received),
                 static_cast<unsigned long long>(c.gaps),
                 static_cast<unsigned long long>(c.rejected), c.rejected > 0 ? ": " : "",
                 c.last_rejection.c_str());
    if (!c.taken_age_ms.empty()) {
      std::fprintf(stderr,
                   "  camera frame age when taken (capture -> host): median %.2f ms, p99 %.2f ms;"
                   " of it published -> taken (transport): median %.2f ms, p99 %.2f ms\n",
                   c.taken_age_ms.quantile(0.5), c.taken_age_ms.quantile(0.99),
                   c.transport_ms.quantile(0.5), c.transport_ms.quantile(0.99));
    }
  }
#endif
  return recorder.snapshots() > 0 ? 0 : 1;
}

const Registrar kRegistrar{Command{"host",
                                   "host pipeline on a recording or the simulator: "
                                   "segmentation → FEM tracking → DEM → snapshots file",
                                   &run_host}};

}  // namespace
}  // namespace imp::cli
