// The planner against an analytic sphere cap (the paper's balloon): canonical coordinates are
// the exact log map at the pole, so every planned pose has a closed-form answer.
#include "target/control/planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "shared/paths/path_builders.hpp"
#include "tests/support/patch_fixtures.hpp"

namespace imp::control {
namespace {

constexpr double kR = 0.10;
const geo::Vec3 kC(0.26, 0.025, 0.08);

struct PlannerTest : ::testing::Test {
  std::unique_ptr<test::PatchFixture> patch = test::make_sphere_cap_patch(kR, 0.045, 0.004, kC);
  Task task;
  PlannerState state;

  void SetUp() override {
    ASSERT_EQ(paths::build_circle({0, 0}, 0.025, 0.025, 0.0, false, 0.03, task.path),
              paths::PathError::kOk);
    task.space = geo::Space::kDcs;
    task.offset = {};
  }
  /// The exponential map at the pole: canonical (u, v) → point on the sphere.
  static geo::Vec3 exp_map(const geo::Vec2& uv) {
    const double theta = uv.norm() / kR, phi = std::atan2(uv.y(), uv.x());
    return kC + kR * geo::Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                               std::cos(theta));
  }
};

TEST_F(PlannerTest, CirclePosesLieAtTheOffsetAboveTheExactSphere) {
  ASSERT_TRUE(validate(task).empty()) << validate(task);
  int walks = 0, ticks = 0;
  double worst_r = 0, worst_theta = 0, worst_axis = 0;
  for (double t = 0.0; t < task.path.duration_s; t += 0.005, ++ticks) {
    Plan out;
    ASSERT_EQ(plan(patch->view(), task, t, state, out), PlanStatus::kOk) << "t = " << t;
    const geo::Vec3 d = out.desired.position - kC;
    worst_r = std::max(worst_r, std::abs(d.norm() - (kR + 0.03)));
    worst_theta = std::max(worst_theta, std::abs(std::acos(d.z() / d.norm()) - 0.025 / kR));
    // Tool z = −n: along the inward radial direction.
    const geo::Vec3 z = out.desired.rotation.col(2);
    worst_axis = std::max(worst_axis, std::acos(std::clamp(-z.dot(d.normalized()), -1.0, 1.0)));
    EXPECT_NEAR(
        (out.desired.rotation.transpose() * out.desired.rotation - geo::Mat3::Identity()).norm(),
        0.0, 1e-12);
    EXPECT_NEAR(out.desired.rotation.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((out.surface_point - exp_map(out.canonical)).norm(), 0.0, 5e-5);
    if (ticks > 0 && out.lookup == geo::LookupPath::kWalk) ++walks;
  }
  EXPECT_LT(worst_r, 1e-4);      // chordal error of 4 mm triangles on R = 10 cm: ≈ 2e-5 m
  EXPECT_LT(worst_theta, 1e-3);  // rad
  EXPECT_LT(worst_axis, 5e-3);   // rad: shaded normals are exact at the vertices
  EXPECT_GE(walks, ticks - 2);   // the walk from last tick's triangle answers
}

TEST_F(PlannerTest, TheCurvedSurfaceOptionPlansOnThePhongSurfaceAndFlatOnEquationSeven) {
  double flat_worst = 0, curved_worst = 0;
  PlannerState flat_state;
  const PlanOptions flat{.curved_surface = false};
  for (double t = 0.0; t < task.path.duration_s; t += 0.005) {
    Plan c, f;
    ASSERT_EQ(plan(patch->view(), task, t, state, c), PlanStatus::kOk);
    ASSERT_EQ(plan(patch->view(), task, t, flat_state, f, flat), PlanStatus::kOk);
    ASSERT_EQ(c.triangle, f.triangle);
    flat_worst = std::max(flat_worst, std::abs((f.desired.position - kC).norm() - (kR + 0.03)));
    curved_worst =
        std::max(curved_worst, std::abs((c.desired.position - kC).norm() - (kR + 0.03)));
  }
  EXPECT_GT(flat_worst, 5e-6);  // 4 mm triangles: a sagitta of ~2e-5 m
  EXPECT_LT(curved_worst, flat_worst / 10);
}

TEST_F(PlannerTest, GroupAFollowsTheCanonicalXAxisAndGroupBThePrincipalTangent) {
  Plan out;
  ASSERT_EQ(plan(patch->view(), task, 0.0, state, out), PlanStatus::kOk);
  // At t = 0 the point is at azimuth 0, θ = 0.25: ∂/∂u of the exponential map is
  // (cos θ, 0, −sin θ).
  const double th = 0.025 / kR;
  EXPECT_NEAR(out.desired.rotation.col(0).dot(geo::Vec3(std::cos(th), 0, -std::sin(th))), 1.0,
              1e-4);
  for (std::uint32_t k = 0; k < patch->topology.triangle_count; ++k)
    patch->topology.principal_tangent_scs[k] = geo::Vec2(0.0, 1.0);
  task.group = geo::TangentGroup::kPrincipal;
  PlannerState fresh;
  ASSERT_EQ(plan(patch->view(), task, 0.0, fresh, out), PlanStatus::kOk);
  EXPECT_NEAR(out.desired.rotation.col(0).dot(geo::Vec3(0, 1, 0)), 1.0, 1e-4);
  // A spin of π/2 about the tool axis turns x into the old y.
  task.spin_rad = M_PI / 2;
  Plan spun;
  ASSERT_EQ(plan(patch->view(), task, 0.0, fresh, spun), PlanStatus::kOk);
  EXPECT_NEAR(spun.desired.rotation.col(0).dot(out.desired.rotation.col(1)), 1.0, 1e-9);
}

// Plan::velocity and Plan::angular_velocity against central differences of the planned pose
// on the same snapshot, while the offset also ramps: ṗ_d = T_p ḃ + ḋ n + d ṅ and ż = ω × z.
TEST_F(PlannerTest, TheTwistIsTheTimeDerivativeOfThePlannedPose) {
  task.offset.rate_m_per_s = -0.004;  // the ramp adds ḋ n; d stays near +3 cm
  const double h = 1e-6;
  int compared = 0;
  double worst_v = 0.0, worst_w = 0.0, worst_speed = 0.0;
  for (double t = 0.01; t < task.path.duration_s; t += 0.0173) {
    Plan at, before, after;
    PlannerState s0, s1, s2;
    ASSERT_EQ(plan(patch->view(), task, t, s0, at), PlanStatus::kOk);
    ASSERT_EQ(plan(patch->view(), task, t - h, s1, before), PlanStatus::kOk);
    ASSERT_EQ(plan(patch->view(), task, t + h, s2, after), PlanStatus::kOk);
    // The map is smooth inside a triangle only: compare where the three samples share one.
    if (before.triangle != at.triangle || after.triangle != at.triangle) continue;
    ++compared;
    const geo::Vec3 v_fd = (after.desired.position - before.desired.position) / (2 * h);
    worst_v = std::max(worst_v, (at.velocity - v_fd).norm() / v_fd.norm());
    const geo::Vec3 z = at.desired.rotation.col(2);
    const geo::Vec3 z_fd = (after.desired.rotation.col(2) - before.desired.rotation.col(2)) / (2 * h);
    worst_w = std::max(worst_w, (at.angular_velocity.cross(z) - z_fd).norm());
    EXPECT_NEAR(at.angular_velocity.dot(z), 0.0, 1e-12) << "no turn about the tool axis";
    // On the sphere the tool's tangential speed is (R + d) sin(s/R) |u̇| / s, s = 2.5 cm.
    const double d = at.offset_m, s = 0.025;
    const double tangential = (kR + d) * std::sin(s / kR) * 0.025 / s;
    const geo::Vec3 radial = (at.desired.position - kC).normalized();
    const geo::Vec3 v_t = at.velocity - at.velocity.dot(radial) * radial;
    worst_speed = std::max(worst_speed, std::abs(v_t.norm() - tangential) / tangential);
  }
  EXPECT_GE(compared, 40);
  EXPECT_LT(worst_v, 1e-4);  // relative: the difference quotient's own error is ~1e-7
  EXPECT_LT(worst_w, 1e-4);  // rad/s, against |ω| ≈ 0.25 · 0.25 rad/s
  EXPECT_LT(worst_speed, 0.03) << "flat 4 mm triangles against the exact sphere";
}

TEST_F(PlannerTest, VertexVelocitiesPredictThePointAndJoinItsVelocity) {
  std::vector<geo::Vec3> velocity(patch->state.vertex_count, geo::Vec3(0.002, -0.001, 0.01));
  PlanOptions ahead;
  ahead.vertex_velocity = velocity.data();
  ahead.extrapolate_s = 0.05;
  PlannerState s0, s1;
  Plan now, predicted;
  ASSERT_EQ(plan(patch->view(), task, 1.3, s0, now), PlanStatus::kOk);
  ASSERT_EQ(plan(patch->view(), task, 1.3, s1, predicted, ahead), PlanStatus::kOk);
  EXPECT_NEAR((predicted.desired.position - now.desired.position - 0.05 * velocity[0]).norm(), 0.0,
              1e-15);
  EXPECT_NEAR((predicted.velocity - now.velocity - velocity[0]).norm(), 0.0, 1e-15);
  // A non-finite vertex velocity predicts nothing rather than poisoning the pose.
  velocity.assign(velocity.size(), geo::Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  PlannerState s2;
  ASSERT_EQ(plan(patch->view(), task, 1.3, s2, predicted, ahead), PlanStatus::kOk);
  EXPECT_EQ(predicted.desired.position, now.desired.position);
}

TEST_F(PlannerTest, ThePressingVelocityFieldTakesOverAsTheOffsetFallsToZero) {
  const geo::Vec3 hover(0.0, 0.0, 0.01), press(0.0, 0.0, 0.002);
  std::vector<geo::Vec3> hovering(patch->state.vertex_count, hover);
  std::vector<geo::Vec3> pressing(patch->state.vertex_count, press);
  PlanOptions ahead;
  ahead.vertex_velocity = hovering.data();
  ahead.vertex_velocity_pressing = pressing.data();
  ahead.pressing_blend_m = 0.005;
  ahead.extrapolate_s = 0.05;
  // The path's own offset is +3 cm; the profile moves the total to +6 mm, +2.5 mm and −1 mm.
  const geo::Vec3 halfway = 0.5 * (hover + press);
  for (const auto& [total, expected] :
       {std::pair{0.006, hover}, std::pair{0.0025, halfway}, std::pair{-0.001, press}}) {
    task.offset.start_m = total - 0.03;
    PlanOptions still = ahead;
    still.vertex_velocity = nullptr;
    PlannerState s0, s1;
    Plan now, predicted;
    ASSERT_EQ(plan(patch->view(), task, 1.3, s0, now, still), PlanStatus::kOk);
    ASSERT_EQ(plan(patch->view(), task, 1.3, s1, predicted, ahead), PlanStatus::kOk);
    EXPECT_NEAR(predicted.offset_m, total, 1e-12);
    EXPECT_NEAR((predicted.desired.position - now.desired.position - 0.05 * expected).norm(), 0.0,
                1e-15)
        << "offset " << total;
  }
  // Without a blend distance the pressing field takes over at once below zero.
  ahead.pressing_blend_m = 0.0;
  task.offset.start_m = 0.0001 - 0.03;
  PlannerState s2;
  Plan above;
  ASSERT_EQ(plan(patch->view(), task, 1.3, s2, above, ahead), PlanStatus::kOk);
  task.offset.start_m = -0.0001 - 0.03;
  PlannerState s3;
  Plan below;
  ASSERT_EQ(plan(patch->view(), task, 1.3, s3, below, ahead), PlanStatus::kOk);
  EXPECT_NEAR((above.desired.position - below.desired.position).z(),
              0.05 * (hover - press).z() + 0.0002 * above.normal.z(), 1e-6);
}

TEST_F(PlannerTest, AClampedPointHasNoTwist) {
  ASSERT_EQ(paths::build_circle({0, 0}, 0.08, 0.05, 0.0, false, 0.0, task.path),
            paths::PathError::kOk);
  Plan out;
  ASSERT_EQ(plan(patch->view(), task, 0.1, state, out), PlanStatus::kOutsidePatch);
  EXPECT_EQ(out.velocity, geo::Vec3::Zero());
  EXPECT_EQ(out.angular_velocity, geo::Vec3::Zero());
}

TEST_F(PlannerTest, NegativeOffsetPressesBelowTheSurface) {
  task.offset.start_m = -0.05;  // path offset 0.03 + profile −0.05 = −0.02
  Plan out;
  ASSERT_EQ(plan(patch->view(), task, 1.0, state, out), PlanStatus::kOk);
  EXPECT_NEAR(out.offset_m, -0.02, 1e-12);
  EXPECT_NEAR((out.desired.position - kC).norm(), kR - 0.02, 1e-4);
}

TEST_F(PlannerTest, PointsOutsideThePatchAreClampedToTheRim) {
  ASSERT_EQ(paths::build_circle({0, 0}, 0.08, 0.05, 0.0, false, 0.0, task.path),
            paths::PathError::kOk);
  Plan out;
  ASSERT_EQ(plan(patch->view(), task, 0.0, state, out), PlanStatus::kOutsidePatch);
  ASSERT_TRUE(out.desired.position.allFinite());
  const double theta = std::acos((out.surface_point - kC).normalized().z());
  EXPECT_NEAR(theta, 0.045 / kR, 0.01);
}

TEST_F(PlannerTest, NonFiniteTimeIsRejectedAndLeavesThePlanAlone) {
  Plan out;
  out.offset_m = 123.0;
  EXPECT_EQ(plan(patch->view(), task, std::numeric_limits<double>::quiet_NaN(), state, out),
            PlanStatus::kNonFinite);
  EXPECT_EQ(out.offset_m, 123.0);
  geo::PatchView empty;
  EXPECT_EQ(plan(empty, task, 0.0, state, out), PlanStatus::kNoPatch);
}

TEST(TaskValidation, RejectsNonFiniteAndInconsistentTasks) {
  Task t;
  EXPECT_NE(validate(t).find("no segments"), std::string::npos);
  ASSERT_EQ(paths::build_circle({0, 0}, 0.02, 0.02, 0.0, false, 0.03, t.path),
            paths::PathError::kOk);
  EXPECT_TRUE(validate(t).empty());
  Task bad = t;
  bad.path.segments[0].a.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(validate(bad).find("NaN"), std::string::npos);
  bad = t;
  bad.path.segments[0].duration_s = 0.0;
  EXPECT_NE(validate(bad).find("duration"), std::string::npos);
  bad = t;
  bad.offset.min_m = 0.2;
  EXPECT_NE(validate(bad).find("offset profile"), std::string::npos);
  bad = t;
  bad.gains.k_translation_n_per_m.x() = -1.0;
  EXPECT_NE(validate(bad).find("gain"), std::string::npos);
}

}  // namespace
}  // namespace imp::control
