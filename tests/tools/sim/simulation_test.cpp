// The stepped simulation and its ground-truth log: two runs of the same scenario and seeds give
// byte-identical logs (hash compared), a changed seed changes them, the log holds the documented
// layout (docs/ground-truth.md) and reads back to exactly what the run saw.
#include "tools/sim/simulation.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/truth.hpp"

namespace imp::sim {
namespace {

namespace fs = std::filesystem;

class LogDir {
 public:
  LogDir() {
    std::string tmpl = (fs::temp_directory_path() / "imp-sim-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~LogDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] std::string sub(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// FNV-1a 64 of a file's bytes.
std::uint64_t hash_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::uint64_t h = 0xCBF29CE484222325ull;
  char buf[1 << 16];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h = (h ^ static_cast<unsigned char>(buf[i])) * 0x100000001B3ull;
    }
  }
  return h;
}

std::map<std::string, std::uint64_t> hash_dir(const std::string& dir) {
  std::map<std::string, std::uint64_t> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    out[e.path().filename().string()] = hash_file(e.path().string());
  }
  return out;
}

// A short run with everything that draws random numbers switched on: breathing balloon, camera
// noise, frame loss on the actuator bus driven by a JointBus on a socketpair would add a second
// party; the in-process torque source is the gravity compensation.
void run_short(const Scenario& sc, const std::string& log_dir, double seconds) {
  SimulationOptions options;
  options.log_dir = log_dir;
  options.frame_images_every = 10;
  Simulation sim(sc, options);
  const auto& g = sc.physics.gravity_m_s2;
  auto hold = std::make_shared<GravityCompensation>(resolved_urdf_path(sc.robot),
                                                    Eigen::Vector3d(g[0], g[1], g[2]));
  auto gq = std::make_shared<std::vector<double>>(5);
  sim.set_torque_source([hold, gq](const World& w, std::span<double> tau) {
    hold->torques(w.joint_positions(), *gq);
    for (std::size_t j = 0; j < tau.size(); ++j) tau[j] += (*gq)[j];
  });
  sim.run_until_ns(std::llround(seconds * 1e9));
  sim.flush();
}

Scenario short_scenario() {
  Scenario sc;  // the paper's deforming set-up, noise on
  sc.run.duration_s = 0.5;
  return sc;
}

TEST(Simulation, TwoSteppedRunsGiveIdenticalLogs) {
  LogDir tmp;
  const Scenario sc = short_scenario();
  run_short(sc, tmp.sub("a"), 0.5);
  run_short(sc, tmp.sub("b"), 0.5);
  const auto a = hash_dir(tmp.sub("a"));
  const auto b = hash_dir(tmp.sub("b"));
  ASSERT_GE(a.size(), 7u);  // scenario, camera, physics, frames, masks, images
  EXPECT_EQ(a, b);
  for (const char* f : {"scenario.toml", "camera.csv", "physics.csv", "frames.csv", "masks.bin",
                        "depth_000000.pgm", "color_000010.ppm"}) {
    EXPECT_TRUE(a.count(f)) << f;
  }

  // Another camera seed: the delivered images differ, the truth does not.
  Scenario other = sc;
  other.camera.seed = sc.camera.seed + 1;
  run_short(other, tmp.sub("c"), 0.5);
  const auto c = hash_dir(tmp.sub("c"));
  EXPECT_NE(a.at("depth_000000.pgm"), c.at("depth_000000.pgm"));
  EXPECT_NE(a.at("frames.csv"), c.at("frames.csv"));  // valid_depth_pixels
  EXPECT_EQ(a.at("masks.bin"), c.at("masks.bin"));
  EXPECT_EQ(a.at("physics.csv"), c.at("physics.csv"));
}

TEST(Simulation, FramesFallDueAtTheCameraRate) {
  EXPECT_EQ(frame_time_ns(0, 30.0), 0);
  EXPECT_EQ(frame_time_ns(1, 30.0), 33'333'333);
  EXPECT_EQ(frame_time_ns(30, 30.0), 1'000'000'000);
  SimulationOptions options;
  Scenario sc = short_scenario();
  Simulation sim(sc, options);
  sim.run_until_ns(1'000'000'000);
  EXPECT_EQ(sim.frames_rendered(), 30u);
  EXPECT_EQ(sim.last_frame().capture_time_ns, 967'000'000);  // first step at or after 29/30 s
  EXPECT_EQ(sim.last_frame().sequence, 29u);
}

TEST(Simulation, GroundTruthLogHasTheDocumentedLayoutAndReadsBack) {
  LogDir tmp;
  const Scenario sc = short_scenario();
  SimulationOptions options;
  options.log_dir = tmp.sub("log");
  Simulation sim(sc, options);
  std::vector<StepRecord> steps;
  std::vector<FrameGroundTruth> truths;
  struct Keep : FrameSink {
    std::vector<FrameGroundTruth>* out;
    void on_frame(const host::RgbdFrame&, const FrameGroundTruth& t) override { out->push_back(t); }
  } keep;
  keep.out = &truths;
  sim.add_frame_sink(keep);
  while (sim.now_ns() < 400'000'000) {
    sim.step();
    steps.push_back(sim.world().last_step());
  }
  sim.flush();

  // Headers as docs/ground-truth.md documents them.
  std::ifstream physics(tmp.sub("log/physics.csv"));
  std::string header;
  std::getline(physics, header);
  EXPECT_EQ(header,
            "t_ns,radius_m,q_waist,q_shoulder,q_elbow,q_wrist_pitch,q_wrist_roll,qd_waist,"
            "qd_shoulder,qd_elbow,qd_wrist_pitch,qd_wrist_roll,tau_waist,tau_shoulder,tau_elbow,"
            "tau_wrist_pitch,tau_wrist_roll,tool_x_m,tool_y_m,tool_z_m,tool_qw,tool_qx,tool_qy,"
            "tool_qz,tool_vx_m_s,tool_vy_m_s,tool_vz_m_s,in_contact,penetration_m,"
            "penetration_rate_m_s,force_n,force_x_n,force_y_n,force_z_n");
  std::ifstream frames(tmp.sub("log/frames.csv"));
  std::getline(frames, header);
  EXPECT_EQ(header,
            "sequence,capture_time_ns,radius_m,object_pixels,robot_pixels,valid_depth_pixels,"
            "patch_visible_fraction");

  const GroundTruthReader log(tmp.sub("log"));
  EXPECT_EQ(to_toml(log.scenario()), to_toml(sc));
  EXPECT_EQ(log.joint_names().size(), 5u);
  ASSERT_EQ(log.steps().size(), steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const StepRecord& a = steps[i];
    const StepRecord& b = log.steps()[i];
    ASSERT_EQ(a.t_ns, b.t_ns);
    ASSERT_EQ(a.radius_m, b.radius_m);  // exact: shortest round-trip decimal form
    for (std::size_t j = 0; j < 5; ++j) {
      ASSERT_EQ(a.q_rad[j], b.q_rad[j]);
      ASSERT_EQ(a.qd_rad_s[j], b.qd_rad_s[j]);
      ASSERT_EQ(a.tau_nm[j], b.tau_nm[j]);
    }
    ASSERT_EQ(a.T_base_tool.translation(), b.T_base_tool.translation());
    ASSERT_LT((a.T_base_tool.linear() - b.T_base_tool.linear()).norm(), 1e-14);
    ASSERT_EQ(a.contact.force_n, b.contact.force_n);
    ASSERT_EQ(a.contact.in_contact, b.contact.in_contact);
  }
  // R(t) in the log is the scenario's law at the step's time.
  const Balloon balloon(sc.object);
  for (const StepRecord& r : log.steps()) {
    ASSERT_EQ(r.radius_m, balloon.radius_m(1e-9 * static_cast<double>(r.t_ns)));
  }
  EXPECT_EQ(log.step_at(123'456'789).t_ns, 123'000'000);
  EXPECT_THROW((void)log.step_at(-1), std::out_of_range);
  EXPECT_THROW((void)log.step_at(400'000'000), std::out_of_range);
  // Without torques the arm sinks onto the balloon: the log holds the contact and the surface
  // query answers with the dent the tool makes then.
  std::size_t touching = 0;
  for (const StepRecord& r : log.steps()) touching += r.contact.in_contact && r.contact.force_n > 0.0;
  EXPECT_GT(touching, 10u);
  const StepRecord& last = log.steps().back();
  ASSERT_TRUE(last.contact.in_contact);
  const std::int64_t t_last = last.t_ns;
  const double R_last = balloon.radius_m(1e-9 * static_cast<double>(t_last));
  EXPECT_NEAR(log.surface_point(last.contact.normal_base, t_last).distance_m,
              R_last - last.contact.penetration_m, 1e-12);
  const Eigen::Vector3d side(-1.0, 0.0, 0.3);  // far from the dent
  EXPECT_DOUBLE_EQ(log.surface_point(side, t_last).distance_m, R_last);
  EXPECT_NEAR(log.surface_point(side, t_last).point_base_m.x(),
              0.26 - R_last / std::sqrt(1.09), 1e-15);

  // Frames: one row and one mask per rendered frame, matching the in-memory truth.
  ASSERT_EQ(log.frames().size(), truths.size());
  ASSERT_EQ(truths.size(), 12u);
  for (std::size_t k = 0; k < truths.size(); ++k) {
    EXPECT_EQ(log.frames()[k].sequence, truths[k].sequence);
    EXPECT_EQ(log.frames()[k].capture_time_ns, truths[k].capture_time_ns);
    EXPECT_EQ(log.frames()[k].radius_m, truths[k].radius_m);
    EXPECT_EQ(log.frames()[k].object_pixels, truths[k].object_pixels);
    EXPECT_EQ(log.frames()[k].robot_pixels, truths[k].robot_pixels);
    EXPECT_EQ(log.frames()[k].patch_visible_fraction, truths[k].patch_visible_fraction);
    EXPECT_GT(truths[k].robot_pixels, 0u);
    EXPECT_GT(truths[k].patch_visible_fraction, 0.0);
    EXPECT_LT(truths[k].patch_visible_fraction, 1.0);
  }
  EXPECT_GT(truths.back().radius_m, truths.front().radius_m);  // breathing in
  std::size_t masks = 0;
  log.for_each_mask([&](std::uint64_t seq, std::int64_t t, std::span<const std::uint8_t> labels) {
    ASSERT_LT(masks, truths.size());
    EXPECT_EQ(seq, truths[masks].sequence);
    EXPECT_EQ(t, truths[masks].capture_time_ns);
    EXPECT_TRUE(std::equal(labels.begin(), labels.end(), truths[masks].label.begin()));
    ++masks;
  });
  EXPECT_EQ(masks, truths.size());
  // The camera as logged.
  EXPECT_EQ(log.camera().intrinsics.fx, sim.renderer().camera_model().intrinsics.fx);
  EXPECT_LT((log.camera().T_base_camera.matrix() -
             sim.renderer().camera_model().T_base_camera.matrix()).norm(), 1e-15);
}

TEST(Simulation, LabelRunsRoundTripAndDamageIsReported) {
  std::vector<std::uint8_t> labels(1000, 0);
  for (std::size_t i = 100; i < 400; ++i) labels[i] = 1;
  for (std::size_t i = 380; i < 420; ++i) labels[i] = 2;
  std::vector<std::uint32_t> runs;
  encode_label_runs(labels, runs);
  EXPECT_EQ(runs.size(), 4u);
  std::vector<std::uint8_t> back;
  decode_label_runs(runs, labels.size(), back);
  EXPECT_EQ(back, labels);
  EXPECT_THROW(decode_label_runs(runs, 999, back), std::runtime_error);
  EXPECT_THROW(decode_label_runs(runs, 1001, back), std::runtime_error);
}

TEST(Simulation, DamagedLogIsReportedWithFileAndLine) {
  LogDir tmp;
  run_short(short_scenario(), tmp.sub("log"), 0.05);
  {
    std::ofstream out(tmp.sub("log/physics.csv"), std::ios::app);
    out << "12,not-a-number\n";
  }
  try {
    GroundTruthReader r(tmp.sub("log"));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("physics.csv:52"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imp::sim
