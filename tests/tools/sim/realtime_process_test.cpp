// `imp sim` in real time as a separate process: it listens on a Unix socket, this test connects
// the target's JointBus to it and closes the loop across the two processes with gravity
// compensation computed from the actuators' replies (τ = g(q) by the target's robot model), on
// the wall clock. The arm must hold its pose, every joint must answer, and the simulator must
// end by itself after its run length with a summary line.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "target/bus/joint_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/scenario.hpp"

extern char** environ;

namespace imp::sim {
namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

TEST(ImpSimProcess, HoldsTheArmAgainstGravityOverTheSocketInRealTime) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "imp-simrt-XXXXXX").string();
  ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
  const std::string dir = tmpl;
  const std::string socket = dir + "/can.sock";
  const std::string out_file = dir + "/stdout.txt";
  const std::string scenario_file = std::string(IMP_TEST_SOURCE_DIR) + "/tools/scenarios/default.toml";

  const Scenario sc = load_scenario(scenario_file);
  const auto& g = sc.physics.gravity_m_s2;
  GravityCompensation gravity(resolved_urdf_path(sc.robot), Eigen::Vector3d(g[0], g[1], g[2]));

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args{IMP_BINARY, "sim", "--scenario", scenario_file, "--can-socket",
                                socket, "--connect-timeout", "20", "--seconds", "2",
                                "--no-render", "--log", dir + "/log"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, IMP_BINARY, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);

  // Connect once the simulator listens.
  std::unique_ptr<bus::UnixCanBus> can;
  for (int i = 0; i < 2000 && !can; ++i) {
    auto r = bus::UnixCanBus::connect(socket);
    if (r.ok()) {
      can = std::move(r.bus);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ASSERT_TRUE(can) << "imp sim did not listen on " << socket;

  // The simulation starts when we connect: be ready to command at once.
  bus::JointBus joints(*can, sc.actuators.joint_bus_config());
  ASSERT_TRUE(joints.enter_motor_mode().ok());

  std::vector<double> q(5), q_first(5), tau(5);
  bool have_first = false;
  std::vector<double> worst(5, 0.0);
  std::int64_t worst_age = 0;
  bool closed = false;
  const std::int64_t t0 = monotonic_ns();
  while (monotonic_ns() - t0 < 10'000'000'000) {  // the simulator stops after 2 s of its time
    const std::int64_t now = monotonic_ns();
    const bus::PollResult p = joints.poll(now);
    if (p.bus == bus::BusStatus::kClosed) {
      closed = true;
      break;
    }
    bool all = true;
    for (std::size_t j = 0; j < 5; ++j) {
      all = all && joints.feedback(j).reply_count > 0;
      q[j] = joints.feedback(j).q_rad;
    }
    if (all) {
      if (!have_first) {
        q_first = q;
        have_first = true;
      }
      for (std::size_t j = 0; j < 5; ++j) {
        worst[j] = std::max(worst[j], std::abs(q[j] - q_first[j]));
      }
      worst_age = std::max(worst_age, joints.max_feedback_age_ns(now));
      gravity.torques(q, tau);
      (void)joints.send_torques(tau);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a 200 Hz controller
  }
  EXPECT_TRUE(closed) << "the simulator did not end its run";
  ASSERT_TRUE(have_first) << "no replies from every joint";
  // The gravity-loaded joints hold; the unloaded wrist roll may creep because a zero torque is
  // not representable in the 12-bit MIT torque field (see controller_loop_test.cpp).
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_LT(worst[j], 0.03) << "joint " << j << " drift [rad] while holding against gravity";
  }
  EXPECT_LT(worst[4], 0.15) << "wrist roll drift [rad]";
  EXPECT_LT(worst_age, 500'000'000) << "feedback age [ns]";

  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  std::ifstream out(out_file);
  std::stringstream ss;
  ss << out.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("waiting for the controller on " + socket), std::string::npos) << text;
  EXPECT_NE(text.find("t=   1.00 s"), std::string::npos) << "progress line\n" << text;
  EXPECT_NE(text.find("2.000 s simulated, 2000 steps"), std::string::npos) << text;
  EXPECT_NE(text.find("can rx "), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(dir + "/log/physics.csv"));
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

TEST(ImpSimProcess, HelpListsEveryOptionAndBadInputFails) {
  auto run = [](const std::string& args) {
    const std::string cmd = std::string(IMP_BINARY) + " sim " + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string text;
    char buf[512];
    while (p && fgets(buf, sizeof(buf), p)) text += buf;
    const int status = p ? pclose(p) : -1;
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, text);
  };
  const auto [rc, help] = run("--help");
  EXPECT_EQ(rc, 0);
  for (const char* opt : {"--scenario", "--can-socket", "--connect-timeout", "--seconds", "--log",
                          "--frame-images", "--hold", "--no-render", "--stepped", "--quiet",
                          "--print-scenario", "--print-reference"}) {
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  }
  const auto [rc_bad, bad] = run("--scenario /nonexistent.toml");
  EXPECT_NE(rc_bad, 0);
  EXPECT_NE(bad.find("/nonexistent.toml"), std::string::npos) << bad;
  const auto [rc_opt, opt] = run("--bogus");
  EXPECT_NE(rc_opt, 0);
  EXPECT_NE(opt.find("--bogus"), std::string::npos) << opt;
  const auto [rc_num, num] = run("--scenario x.toml --seconds -3");
  EXPECT_NE(rc_num, 0);
  EXPECT_NE(num.find("--seconds"), std::string::npos) << num;
}

}  // namespace
}  // namespace imp::sim
