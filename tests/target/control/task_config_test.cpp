// Tasks from configuration files: every path kind builds, bad values are named by key.
#include "target/control/task_config.hpp"

#include <gtest/gtest.h>

#include "shared/config/config.hpp"

namespace imp::control {
namespace {

TaskConfig load(const std::string& text) {
  TaskConfig c;
  config::load_string(text, "task.toml", [&](config::Section& s) {
    s.table(
        "task", [&](config::Section& t) { bind(t, c); }, "");
  });
  return c;
}

TEST(TaskConfig, EveryKindBuildsAValidTask) {
  for (const char* kind : {"circle", "combined", "spiral", "raster", "polyline", "hover"}) {
    const TaskConfig c = load(std::string("[task]\nkind = \"") + kind + "\"\n");
    Task t;
    EXPECT_EQ(build_task(c, t), "") << kind;
    EXPECT_GT(t.path.segment_count, 0u) << kind;
    EXPECT_GT(t.path.duration_s, 0.0) << kind;
  }
}

TEST(TaskConfig, FieldsReachTheTask) {
  const TaskConfig c = load(
      "[task]\nkind = \"circle\"\nspace = \"scs\"\ngroup = \"B\"\nradius = 0.02\nspeed = 0.01\n"
      "offset = 0.01\n[task.offset_profile]\nstart = 0.0\nrate = -0.01\nmin = -0.06\n"
      "[task.gains]\ntranslational_stiffness = [100.0, 100.0, 50.0]\n");
  Task t;
  ASSERT_EQ(build_task(c, t), "");
  EXPECT_EQ(t.space, geo::Space::kScs);
  EXPECT_EQ(t.group, geo::TangentGroup::kPrincipal);
  EXPECT_NEAR(t.path.duration_s, 2 * M_PI * 0.02 / 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(t.offset.at(10.0), -0.06);  // the ramp is clamped at min
  EXPECT_DOUBLE_EQ(t.gains.k_translation_n_per_m.z(), 50.0);
}

TEST(TaskConfig, BadValuesAreNamedByKey) {
  const auto message = [](const std::string& text) {
    try {
      (void)load(text);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("[task]\nkind = \"zigzag\"\n").find("task.kind"), std::string::npos);
  EXPECT_NE(message("[task]\nspeed = -1.0\n").find("task.speed"), std::string::npos);
  EXPECT_NE(message("[task]\npoints = [0.0, 0.0, 0.1, 0.0, 0.2]\n").find("task.points"),
            std::string::npos);
  EXPECT_NE(message("[task.offset_profile]\nmin = 0.1\nmax = 0.0\n").find("offset_profile.min"),
            std::string::npos);
  // A raster over a non-convex polygon fails when the task is built, with the reason.
  TaskConfig c =
      load("[task]\nkind = \"raster\"\npoints = [0,0, 0.02,0, 0.01,0.005, 0.02,0.02, 0,0.02]\n");
  Task t;
  EXPECT_NE(build_task(c, t).find("raster"), std::string::npos);
}

}  // namespace
}  // namespace imp::control
