// The balloon model: R(t), the contact force law (stiffness rising with R, zero out of contact,
// continuous at first contact, never pulling), the dent and the exact surface queries.
#include "tools/sim/balloon.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace imp::sim {
namespace {

ObjectConfig still_at(double radius_m) {
  ObjectConfig o;
  o.motion = ObjectMotion::kStill;
  o.still_radius_m = radius_m;
  return o;
}

// Tip sphere centre that penetrates the balloon by δ at the pole (the tip moving with v).
Eigen::Vector3d tip_at_pole(const Balloon& b, double radius_m, double delta_m) {
  return b.center_base_m() +
         Eigen::Vector3d(0.0, 0.0, radius_m + b.config().contact.tip_radius_m - delta_m);
}

TEST(Balloon, RadiusBreathesBetweenMinAndMaxAtTheFrequency) {
  ObjectConfig o;  // deforming 0.10 .. 0.11 m at 0.5 Hz
  const Balloon b(o);
  EXPECT_DOUBLE_EQ(b.radius_m(0.0), 0.10);
  EXPECT_DOUBLE_EQ(b.radius_m(1.0), 0.11);  // half a period
  EXPECT_NEAR(b.radius_m(2.0), 0.10, 1e-15);
  EXPECT_NEAR(b.radius_m(0.5), 0.105, 1e-15);
  for (double t = 0.0; t < 4.0; t += 0.01) {
    EXPECT_GE(b.radius_m(t), 0.10 - 1e-15);
    EXPECT_LE(b.radius_m(t), 0.11 + 1e-15);
    const double h = 1e-6;
    EXPECT_NEAR(b.radius_rate_m_s(t), (b.radius_m(t + h) - b.radius_m(t - h)) / (2 * h), 1e-8);
  }
  o.phase_rad = std::numbers::pi;
  EXPECT_DOUBLE_EQ(Balloon(o).radius_m(0.0), 0.11);
  EXPECT_EQ(Balloon(still_at(0.105)).radius_m(3.7), 0.105);
  EXPECT_EQ(Balloon(still_at(0.105)).radius_rate_m_s(3.7), 0.0);
}

TEST(Balloon, StiffnessRisesWithRadius) {
  const Balloon b{ObjectConfig{}};
  const double k10 = b.stiffness_n_per_m(0.10);
  const double k105 = b.stiffness_n_per_m(0.105);
  const double k11 = b.stiffness_n_per_m(0.11);
  EXPECT_EQ(k10, ObjectConfig{}.contact.stiffness_at_r_min_n_per_m);
  EXPECT_EQ(k11, ObjectConfig{}.contact.stiffness_at_r_max_n_per_m);
  EXPECT_LT(k10, k105);
  EXPECT_LT(k105, k11);
  EXPECT_NEAR(k105, 0.5 * (k10 + k11), 1e-9);
}

TEST(Balloon, StaticPressGivesTheConfiguredLawAtSeveralRadiiAndDepths) {
  for (const double R : {0.10, 0.1025, 0.105, 0.11}) {
    const Balloon b(still_at(R));
    const double k = b.stiffness_n_per_m(R);
    for (const double delta : {0.0005, 0.002, 0.005, 0.01, 0.02}) {
      const ContactState c = b.contact(tip_at_pole(b, R, delta), Eigen::Vector3d::Zero(), 1.0);
      ASSERT_TRUE(c.in_contact) << R << " " << delta;
      EXPECT_NEAR(c.penetration_m, delta, 1e-15);
      EXPECT_NEAR(c.force_n, k * delta, 1e-12 * k);
      EXPECT_NEAR(c.force_base_n.z(), k * delta, 1e-12 * k);
      EXPECT_NEAR(c.force_base_n.head<2>().norm(), 0.0, 1e-15);
    }
  }
  // Off the pole the force is along the outward normal.
  const Balloon b(still_at(0.10));
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  const Eigen::Vector3d p = b.center_base_m() + (0.10 + 0.006 - 0.004) * n;
  const ContactState c = b.contact(p, Eigen::Vector3d::Zero(), 0.0);
  EXPECT_NEAR(c.penetration_m, 0.004, 1e-15);
  EXPECT_NEAR((c.force_base_n - 250.0 * 0.004 * n).norm(), 0.0, 1e-12);
}

TEST(Balloon, DampingTermFollowsThePenetrationRate) {
  const Balloon b(still_at(0.10));
  const double k = b.stiffness_n_per_m(0.10);
  const double c_damp = b.config().contact.damping_n_s_per_m2;
  const double delta = 0.004;
  const Eigen::Vector3d v_down(0.0, 0.0, -0.05);  // pressing in: δ̇ = +0.05 m/s
  const ContactState in = b.contact(tip_at_pole(b, 0.10, delta), v_down, 0.0);
  EXPECT_NEAR(in.penetration_rate_m_s, 0.05, 1e-15);
  EXPECT_NEAR(in.force_n, k * delta + c_damp * delta * 0.05, 1e-12);
  // A breathing balloon pushes on a still tip: δ̇ = Ṙ.
  ObjectConfig o;
  const Balloon breathing(o);
  const double t = 0.5;  // Ṙ at its largest
  const double R = breathing.radius_m(t);
  const ContactState br = breathing.contact(tip_at_pole(breathing, R, delta), Eigen::Vector3d::Zero(), t);
  EXPECT_NEAR(br.penetration_rate_m_s, breathing.radius_rate_m_s(t), 1e-15);
  EXPECT_GT(br.force_n, breathing.stiffness_n_per_m(R) * delta);
}

TEST(Balloon, NoForceOutOfContact) {
  const Balloon b(still_at(0.10));
  for (const double gap : {1e-9, 1e-4, 0.01, 0.5}) {
    const ContactState c = b.contact(tip_at_pole(b, 0.10, -gap), Eigen::Vector3d(0, 0, -1.0), 0.0);
    EXPECT_FALSE(c.in_contact);
    EXPECT_EQ(c.force_n, 0.0);
    EXPECT_EQ(c.force_base_n, Eigen::Vector3d::Zero());
  }
  // Below the base plane (inside the platform) is never the dome.
  const Eigen::Vector3d below = b.center_base_m() + Eigen::Vector3d(0.09, 0.0, -0.01);
  EXPECT_FALSE(b.contact(below, Eigen::Vector3d::Zero(), 0.0).in_contact);
}

TEST(Balloon, ForceIsContinuousAtFirstContactEvenWhenFast) {
  const Balloon b(still_at(0.10));
  const Eigen::Vector3d fast(0.0, 0.0, -2.0);  // 2 m/s into the surface
  double previous = 0.0;
  for (double delta = -1e-4; delta <= 1e-4; delta += 1e-6) {
    const double f = b.contact(tip_at_pole(b, 0.10, delta), fast, 0.0).force_n;
    EXPECT_LE(std::abs(f - previous), 2e-3) << delta;  // Lipschitz: no jump at δ = 0
    previous = f;
  }
  EXPECT_LT(b.contact(tip_at_pole(b, 0.10, 1e-9), fast, 0.0).force_n, 1e-6);
}

TEST(Balloon, ForceNeverPullsWhenTheTipWithdrawsFast) {
  const Balloon b(still_at(0.10));
  const ContactState c =
      b.contact(tip_at_pole(b, 0.10, 0.002), Eigen::Vector3d(0.0, 0.0, 5.0), 0.0);
  EXPECT_TRUE(c.in_contact);
  EXPECT_EQ(c.force_n, 0.0);
}

TEST(Balloon, SurfacePointWithoutDentIsTheSphere) {
  ObjectConfig o;
  const Balloon b(o);
  const Eigen::Vector3d w = Eigen::Vector3d(0.2, 0.4, 0.8).normalized();
  const SurfacePoint s = b.surface_point(3.0 * w, 1.0);
  EXPECT_NEAR((s.point_base_m - (b.center_base_m() + 0.11 * w)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((s.normal_base - w).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.distance_m, 0.11);
}

TEST(Balloon, DentedSurfacePointAndNormalMatchTheImplicitSurface) {
  const Balloon b(still_at(0.10));
  const ContactState c = b.contact(tip_at_pole(b, 0.10, 0.01), Eigen::Vector3d::Zero(), 0.0);
  const Dent dent = b.dent(c, 0.10);
  EXPECT_NEAR(dent.depth_m, 0.01, 1e-15);
  // At the contact direction the surface is pushed in by the full depth.
  EXPECT_NEAR(b.surface_point(Eigen::Vector3d::UnitZ(), 0.0, dent).distance_m, 0.09, 1e-15);
  // Outside the dent's angular radius it is the sphere again.
  const double gw = dent.angular_radius_rad;
  const Eigen::Vector3d far(std::sin(1.01 * gw), 0.0, std::cos(1.01 * gw));
  EXPECT_DOUBLE_EQ(b.surface_point(far, 0.0, dent).distance_m, 0.10);
  // Normal = normalised gradient of f(p) = |p − c| − r(ω), by central differences.
  auto f = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - b.center_base_m();
    return q.norm() - dented_radius_m(dent, 0.10, q.normalized().dot(dent.direction_base));
  };
  for (const double frac : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double g = frac * gw;
    const Eigen::Vector3d w(std::sin(g) * std::cos(0.7), std::sin(g) * std::sin(0.7), std::cos(g));
    const SurfacePoint s = b.surface_point(w, 0.0, dent);
    EXPECT_NEAR(f(s.point_base_m), 0.0, 1e-15);
    Eigen::Vector3d grad;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[a] = 1e-7;
      grad[a] = (f(s.point_base_m + e) - f(s.point_base_m - e)) / 2e-7;
    }
    EXPECT_NEAR((s.normal_base - grad.normalized()).norm(), 0.0, 1e-6) << frac;
  }
}

TEST(Balloon, RayHitFindsTheDomeAndMissesBelowThePlane) {
  const Balloon b(still_at(0.10));
  const Eigen::Vector3d c = b.center_base_m();
  const Eigen::Vector3d o = c + Eigen::Vector3d(0.03, 0.02, 1.0);
  const auto hit = b.ray_hit(o, Eigen::Vector3d(0.0, 0.0, -2.0), 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR((hit->point_base_m - c).norm(), 0.10, 1e-15);
  EXPECT_NEAR(hit->point_base_m.z(), c.z() + std::sqrt(0.01 - 0.03 * 0.03 - 0.02 * 0.02), 1e-15);
  // A horizontal ray below the base plane meets only the hidden half of the sphere.
  EXPECT_FALSE(b.ray_hit(c + Eigen::Vector3d(-1.0, 0.0, -0.02), Eigen::Vector3d::UnitX(), 0.0));
  // A ray that passes beside the balloon.
  EXPECT_FALSE(b.ray_hit(c + Eigen::Vector3d(0.2, 0.0, 1.0), -Eigen::Vector3d::UnitZ(), 0.0));
}

}  // namespace
}  // namespace imp::sim
