// Scenario files: defaults are the paper's set-up, the shipped scenarios load, every bad input
// is reported with file, key and value, the TOML form round-trips, and docs/scenarios.md holds
// the reference generated from the bind() functions.
#include "tools/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace imp::sim {
namespace {

std::string source_dir() {
  const char* d = std::getenv("IMP_SOURCE_DIR");
  return d ? d : IMP_TEST_SOURCE_DIR;
}

// The issues of a file that must fail, as one string ("file: key = value: message" lines).
std::string errors_of(const std::string& text, const std::string& name = "bad.toml") {
  try {
    (void)load_scenario_string(text, name);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultsReproduceThePaperSetUp) {
  const Scenario sc;
  EXPECT_EQ(sc.object.center_base_m[0], 0.26);
  EXPECT_EQ(sc.object.center_base_m[1], 0.025);
  EXPECT_EQ(sc.object.center_base_m[2], 0.08);
  EXPECT_EQ(sc.object.motion, ObjectMotion::kDeforming);
  EXPECT_EQ(sc.object.r_min_m, 0.10);
  EXPECT_EQ(sc.object.r_max_m, 0.11);
  EXPECT_EQ(sc.object.frequency_hz, 0.5);
  EXPECT_EQ(sc.camera.intrinsics.width, 640);
  EXPECT_EQ(sc.camera.intrinsics.height, 480);
  EXPECT_EQ(sc.camera.rate_hz, 30.0);
  EXPECT_EQ(sc.physics.timestep_s, 0.001);
  EXPECT_EQ(sc.actuators.count, 5u);
  EXPECT_EQ(sc.robot.initial, InitialPose::kIk);
  // The camera looks at the balloon: its optical axis passes the look-at point.
  const Eigen::Isometry3d T = sc.camera.T_base_camera();
  const Eigen::Vector3d target(0.26, 0.025, 0.13);
  const Eigen::Vector3d p_cam = T.inverse() * target;
  EXPECT_NEAR(p_cam.x(), 0.0, 1e-12);
  EXPECT_NEAR(p_cam.y(), 0.0, 1e-12);
  EXPECT_GT(p_cam.z(), 0.5);
  // Image rows grow downwards: the base frame's up points to −y of the optical frame.
  EXPECT_LT((T.linear().transpose() * Eigen::Vector3d::UnitZ()).y(), 0.0);
  EXPECT_EQ(bus::validate(sc.actuators.joint_bus_config()), "");
}

TEST(Scenario, EmptyFileGivesTheDefaults) {
  const Scenario sc = load_scenario_string("", "empty.toml");
  EXPECT_EQ(to_toml(sc), to_toml(Scenario{}));
}

TEST(Scenario, ShippedScenariosLoadAndDifferAsNamed) {
  const std::string dir = source_dir() + "/tools/scenarios/";
  const Scenario def = load_scenario(dir + "default.toml");
  EXPECT_EQ(def.object.motion, ObjectMotion::kDeforming);
  EXPECT_EQ(def.object.frequency_hz, 0.5);
  EXPECT_EQ(def.run.duration_s, 20.0);
  const Scenario slow = load_scenario(dir + "deforming_025hz.toml");
  EXPECT_EQ(slow.object.frequency_hz, 0.25);
  const Scenario r10 = load_scenario(dir + "still_r10.toml");
  EXPECT_EQ(r10.object.motion, ObjectMotion::kStill);
  EXPECT_EQ(r10.object.still_radius_m, 0.10);
  const Scenario r11 = load_scenario(dir + "still_r11.toml");
  EXPECT_EQ(r11.object.still_radius_m, 0.11);
}

TEST(Scenario, UnknownKeyNamesFileKeyAndValue) {
  const std::string e = errors_of("[object]\nradius_m = 0.1\n", "world.toml");
  EXPECT_NE(e.find("world.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("object.radius_m"), std::string::npos) << e;
  EXPECT_NE(e.find("0.1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;

  const std::string top = errors_of("[cmaera]\nfx = 600.0\n");
  EXPECT_NE(top.find("cmaera"), std::string::npos) << top;
  EXPECT_NE(top.find("unknown key"), std::string::npos) << top;
}

TEST(Scenario, OutOfRangeValueNamesFileKeyAndValue) {
  const std::string e = errors_of("[camera.noise]\ndropout_probability = 1.5\n", "cam.toml");
  EXPECT_NE(e.find("cam.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("camera.noise.dropout_probability"), std::string::npos) << e;
  EXPECT_NE(e.find("1.5"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;

  const std::string w = errors_of("[camera]\nwidth = 8\n");
  EXPECT_NE(w.find("camera.width"), std::string::npos) << w;
  EXPECT_NE(w.find("8"), std::string::npos) << w;

  const std::string dt = errors_of("[physics]\ntimestep_s = 0.5\n");
  EXPECT_NE(dt.find("physics.timestep_s"), std::string::npos) << dt;
}

TEST(Scenario, WrongTypeNamesFileKeyAndValue) {
  const std::string e = errors_of("[object]\nr_min_m = \"ten\"\n", "t.toml");
  EXPECT_NE(e.find("t.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("object.r_min_m"), std::string::npos) << e;
  EXPECT_NE(e.find("ten"), std::string::npos) << e;
  EXPECT_NE(e.find("wrong type"), std::string::npos) << e;

  const std::string arr = errors_of("[object]\ncenter_base_m = [0.1, 0.2]\n");
  EXPECT_NE(arr.find("object.center_base_m"), std::string::npos) << arr;
}

TEST(Scenario, BadEnumerationNamesTheChoices) {
  const std::string e = errors_of("[object]\nmotion = \"wobbling\"\n");
  EXPECT_NE(e.find("object.motion"), std::string::npos) << e;
  EXPECT_NE(e.find("wobbling"), std::string::npos) << e;
  EXPECT_NE(e.find("still"), std::string::npos) << e;
  EXPECT_NE(e.find("deforming"), std::string::npos) << e;
}

TEST(Scenario, CrossFieldChecksNameTheKey) {
  EXPECT_NE(errors_of("[object]\nr_min_m = 0.2\nr_max_m = 0.1\n").find("object.r_max_m"),
            std::string::npos);
  EXPECT_NE(errors_of("[camera]\nmin_depth_m = 5.0\nmax_depth_m = 1.0\n").find("camera.max_depth_m"),
            std::string::npos);
  EXPECT_NE(errors_of("[camera]\nposition_base_m = [0.0, 0.0, 1.0]\n"
                      "look_at_base_m = [0.0, 0.0, 0.0]\nup_base = [0.0, 0.0, 1.0]\n")
                .find("camera.up_base"),
            std::string::npos);
  EXPECT_NE(errors_of("[scene]\nroom_min_base_m = [0.0, 0.0, 0.0]\n"
                      "room_max_base_m = [1.0, -1.0, 1.0]\n")
                .find("scene.room_max_base_m"),
            std::string::npos);
  // Two actuators with the same motor id.
  const std::string dup = errors_of("[[actuators.actuator]]\nid = 3\n[[actuators.actuator]]\nid = 3\n");
  EXPECT_NE(dup.find("actuators.actuator"), std::string::npos) << dup;
}

TEST(Scenario, EveryIssueIsReportedAtOnce) {
  const std::string e =
      errors_of("[object]\nr_min_m = -1.0\nfoo = 1\n[camera]\nrate_hz = 0.0\n");
  EXPECT_NE(e.find("object.r_min_m"), std::string::npos) << e;
  EXPECT_NE(e.find("object.foo"), std::string::npos) << e;
  EXPECT_NE(e.find("camera.rate_hz"), std::string::npos) << e;
}

TEST(Scenario, MissingFileIsNamed) {
  try {
    (void)load_scenario("/nonexistent/dir/scenario.toml");
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/scenario.toml"), std::string::npos);
  }
}

TEST(Scenario, TomlFormRoundTrips) {
  Scenario sc;
  sc.name = "round trip";
  sc.object.motion = ObjectMotion::kStill;
  sc.object.still_radius_m = 0.105;
  sc.camera.noise.depth_sigma_coeff_per_m = 0.0031;
  sc.camera.seed = 99;
  sc.actuators.actuator[1].bus.direction = -1;
  sc.actuators.actuator[2].silent_from_s = 1.25;
  sc.actuators.frame_loss_probability = 0.01;
  sc.robot.initial = InitialPose::kJoints;
  sc.robot.initial_joints_rad = {0.1, -0.2, 0.3, 0.0, 0.5};
  const std::string text = to_toml(sc);
  const Scenario back = load_scenario_string(text, "round.toml");
  EXPECT_EQ(to_toml(back), text);
  EXPECT_EQ(back.object.still_radius_m, 0.105);
  EXPECT_EQ(back.actuators.actuator[1].bus.direction, -1);
  EXPECT_EQ(back.actuators.actuator[2].silent_from_s, 1.25);
  EXPECT_EQ(back.robot.initial_joints_rad, sc.robot.initial_joints_rad);
}

TEST(Scenario, DocsHoldTheGeneratedReference) {
  const std::string path = source_dir() + "/docs/scenarios.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string reference = scenario_reference_markdown();
  EXPECT_NE(ss.str().find(reference), std::string::npos)
      << "docs/scenarios.md is out of date: regenerate its reference with "
         "`imp sim --print-reference`";
}

}  // namespace
}  // namespace imp::sim
