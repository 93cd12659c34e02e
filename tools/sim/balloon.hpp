// The balloon: a hemisphere of breathing radius R(t) on a table plane at its centre height, and
// the contact force it puts on a spherical tool tip pressing into it. Pure model, no I/O.
//
// Radius (paper Sec. V-B: R between 10 and 11 cm at 0.25 or 0.5 Hz, or still):
//   R(t) = R_min + (R_max − R_min)·(1 − cos(2πft + φ))/2            (deforming)
//   R(t) = R_still                                                  (still)
// Contact of a tip sphere of radius r_tip centred at p (base frame), n = (p − c)/|p − c|:
//   δ = R(t) + r_tip − |p − c|          penetration [m], contact when δ > 0
//   δ̇ = Ṙ(t) − n·ṗ                      penetration rate [m/s]
//   F = max(0, k(R)·δ + c·δ·δ̇)·n       force on the tip, never pulling (Hunt–Crossley-like:
//                                      the damping term vanishes with δ, so F is continuous at
//                                      first contact)
//   k(R) = k_min + (k_max − k_min)·(R − R_min)/(R_max − R_min)   (more air: stiffer)
// Only the dome above the table plane (z ≥ c_z) is the balloon; a tip below the plane is never in
// contact with it (the table itself is not a contact body in the simulation).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "tools/sim/scenario.hpp"

namespace imp::sim {

/// The state of the tip–balloon contact at one instant, as an ideal force sensor reports it.
struct ContactState {
  bool in_contact = false;
  double penetration_m = 0.0;       ///< δ (0 when not in contact)
  double penetration_rate_m_s = 0.0;  ///< δ̇ (0 when not in contact)
  double force_n = 0.0;             ///< |F| ≥ 0
  Eigen::Vector3d force_base_n = Eigen::Vector3d::Zero();  ///< F on the tool tip, base frame
  Eigen::Vector3d normal_base = Eigen::Vector3d::UnitZ();  ///< n, outward from the centre
};

/// The dent the renderer draws: the surface radius along a direction ω is
///   r(ω) = R − depth·b(γ/γ_w),  b(x) = (1 − x²)² for x < 1 else 0,
/// γ the angle between ω and `direction`, γ_w = dent_radius_m / R.
struct Dent {
  double depth_m = 0.0;  ///< 0: no dent
  Eigen::Vector3d direction_base = Eigen::Vector3d::UnitZ();  ///< unit, from the centre
  double angular_radius_rad = 0.3;                            ///< γ_w
};

/// A point of the true balloon surface with its outward unit normal (base frame).
struct SurfacePoint {
  Eigen::Vector3d point_base_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_base = Eigen::Vector3d::UnitZ();
  double distance_m = 0.0;  ///< |point − centre|: R(t), less the dent where there is one
};

class Balloon {
 public:
  explicit Balloon(const ObjectConfig& config);

  /// R(t) [m] at time t [s].
  [[nodiscard]] double radius_m(double t_s) const;
  /// Ṙ(t) [m/s].
  [[nodiscard]] double radius_rate_m_s(double t_s) const;
  /// k(R) [N/m], linear in R between the configured end values (k_min when R_max = R_min).
  [[nodiscard]] double stiffness_n_per_m(double radius_m) const;
  /// The contact law above for the tip at p_tip [m] moving with v_tip [m/s] at time t [s].
  [[nodiscard]] ContactState contact(const Eigen::Vector3d& p_tip_base_m,
                                     const Eigen::Vector3d& v_tip_base_m_s, double t_s) const;
  /// The rendered dent that goes with a contact state at radius R.
  [[nodiscard]] Dent dent(const ContactState& contact, double radius_m) const;

  /// The exact surface the renderer draws, along the direction ω from the centre (normalised
  /// here; a zero ω gives the pole) at time t, dented by `dent` (default: no dent; a log gives
  /// the dent of a time as dent(step.contact, R)). The normal is the gradient of
  /// |p − c| − r(ω): ω itself away from a dent. Directions below the base plane (ω_z < 0) are
  /// answered too although that part of the sphere is not the dome.
  [[nodiscard]] SurfacePoint surface_point(const Eigen::Vector3d& direction_base, double t_s,
                                           const Dent& dent = Dent{}) const;
  /// The first point where the ray origin + s·direction (s > 0) meets the undented dome
  /// (the sphere above the base plane) at time t; nullopt if it misses. For the evaluation of
  /// a measured depth pixel against the true surface.
  [[nodiscard]] std::optional<SurfacePoint> ray_hit(const Eigen::Vector3d& origin_base_m,
                                                    const Eigen::Vector3d& direction_base,
                                                    double t_s) const;

  [[nodiscard]] const Eigen::Vector3d& center_base_m() const { return center_; }
  [[nodiscard]] const ObjectConfig& config() const { return config_; }

 private:
  ObjectConfig config_;
  Eigen::Vector3d center_;
};

/// r(ω)/R profile of the dent: 1 − (depth/R)·b(γ/γ_w). `cos_gamma` = ω·direction.
[[nodiscard]] double dented_radius_m(const Dent& dent, double radius_m, double cos_gamma);

}  // namespace imp::sim
