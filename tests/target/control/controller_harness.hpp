// A controller on a fake bus, for the control tests: the arm's URDF model, a socketpair with
// FakeActuators on its far end, a sphere-cap patch like the paper's balloon and a Controller,
// ticked by a virtual clock (the stepped mode the dry run uses).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>

#include "shared/rt/clock.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "target/control/controller.hpp"
#include "target/control/loop.hpp"
#include "tests/support/patch_fixtures.hpp"
#include "tests/target/bus/fake_actuator.hpp"
#include "tests/target/robot/arm_fixture.hpp"

namespace imp::test {

inline const geo::Vec3 kBalloonCenter{0.26, 0.025, 0.08};

/// A model parsed once per process (parsing allocates; tests share it).
inline const robot::RobotModel& arm_model() {
  static const robot::RobotModel model = [] {
    const robot::ParseResult r = robot::parse_urdf_file(arm_urdf_path());
    if (!r.model) {
      ADD_FAILURE() << r.error;
      std::abort();
    }
    return *r.model;
  }();
  return model;
}

/// Joints that put the tool at `p` with its z axis along `z` (solve_tool_ik).
inline robot::JointVector joints_for(const geo::Vec3& p, const geo::Vec3& z) {
  const robot::RobotModel& m = arm_model();
  robot::RobotWorkspace ws(m);
  robot::JointVector seed(static_cast<Eigen::Index>(m.num_joints()));
  seed.setZero();
  if (seed.size() >= 4) {
    seed[1] = 0.3;
    seed[2] = 0.6;
    seed[3] = 0.6;
  }
  const robot::IkResult r = robot::solve_tool_ik(m, p, z, seed, ws);
  EXPECT_TRUE(r.converged) << "IK residual " << r.residual;
  return r.q_rad;
}

struct ControllerHarness {
  static constexpr std::int64_t kPeriodNs = 5 * rt::kNsPerMs;

  bus::JointBusConfig bus_config;
  bus::UnixCanBus::Pair pair;
  std::unique_ptr<bus::JointBus> joints;
  std::unique_ptr<FakeActuators> actuators;
  std::unique_ptr<PatchFixture> patch;
  std::unique_ptr<control::Controller> controller;
  std::int64_t now_ns = rt::kNsPerSecond;  // the virtual clock
  std::uint64_t sequence = 0;

  explicit ControllerHarness(const control::ControllerConfig& config = {},
                             double sphere_radius_m = 0.10) {
    const robot::RobotModel& m = arm_model();
    bus_config.joint_count = m.num_joints();
    pair = bus::UnixCanBus::make_socket_pair();
    EXPECT_TRUE(pair.ok()) << pair.error;
    joints = std::make_unique<bus::JointBus>(*pair.a, bus_config);
    actuators = std::make_unique<FakeActuators>(*pair.b, bus_config);
    patch = make_sphere_cap_patch(sphere_radius_m, 0.045, 0.005, kBalloonCenter);
    patch->topology.session_id = 1;
    controller = std::make_unique<control::Controller>(config, m, *joints);
    // The tool 3 cm above the pole, pointing down.
    set_joints(
        joints_for(kBalloonCenter + geo::Vec3(0, 0, sphere_radius_m + 0.03), geo::Vec3(0, 0, -1)));
  }

  void set_joints(const robot::JointVector& q) {
    for (Eigen::Index j = 0; j < q.size(); ++j)
      actuators->motor(static_cast<std::size_t>(j)).q_rad = q[j];
  }

  /// One control period: tick, then the actuators answer (their replies are read next tick).
  control::Mode tick() {
    const control::Mode m = controller->tick(now_ns);
    actuators->serve();
    now_ns += kPeriodNs;
    return m;
  }

  control::OfferStatus offer_topology() {
    std::string error;
    const auto s = controller->offer_topology(patch->topology, &error);
    EXPECT_EQ(s, control::OfferStatus::kOk) << error;
    return s;
  }
  /// A snapshot of the patch captured `age_ns` before now.
  control::OfferStatus offer_snapshot(std::int64_t age_ns = 0) {
    return controller->offer_snapshot(patch->state, now_ns - age_ns, ++sequence,
                                      patch->topology.session_id);
  }

  /// Ticks for `seconds`, offering a fresh snapshot every `snapshot_period_ns` (0: none).
  void run(double seconds, std::int64_t snapshot_period_ns = 0) {
    const std::int64_t end = now_ns + rt::s_to_ns(seconds);
    std::int64_t next_snapshot = now_ns;
    while (now_ns < end) {
      if (snapshot_period_ns > 0 && now_ns >= next_snapshot) {
        (void)offer_snapshot();
        next_snapshot += snapshot_period_ns;
      }
      tick();
    }
  }

  const control::Telemetry& last() const { return controller->last_telemetry(); }
};

}  // namespace imp::test
