// The planner of one control tick: canonical path point → desired tool pose Σd (DESIGN.md
// section 5, paper Sec. IV-B/C).
//
//   p(t) in SCS or DCS (paths::sample)
//   → active triangle, walking from last tick's triangle (geo::locate)
//   → barycentric map ψ (DCS) or ζ (SCS) to the physical surface, shaded normal n = Σ bᵢnᵢ
//   → offset d(t) = path offset + offset profile, position r + d·n
//   → orientation from the triangle's reference tangent (Group A / B), tool z = −n
//   → Σd (base frame)
//
// A Task is what the planner follows: the path, the space it is in, the offset profile, the
// tangent group, a spin about the tool axis and the stiffness gains the controller uses while
// following it. Pure, allocation-free and exception-free. @note real-time safe
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "shared/geometry/surface_map.hpp"
#include "shared/paths/path.hpp"
#include "target/control/stiffness_law.hpp"

namespace imp::control {

/// A task: what to draw on the surface and how (DESIGN.md section 4, `Task`).
struct Task {
  paths::Path path;
  geo::Space space = geo::Space::kDcs;
  paths::OffsetProfile offset;  ///< added to the path's own segment offsets
  geo::TangentGroup group = geo::TangentGroup::kAxisAligned;
  double spin_rad = 0.0;  ///< rotation of the tool about its axis, from the tangent frame
  StiffnessGains gains;
};

/// Why a task is unusable: empty = fine. Checks segment count, finite values, positive
/// durations, offset profile ordering, gains ≥ 0. Not real-time (returns a string).
[[nodiscard]] std::string validate(const Task& task);

/// What the planner carries from tick to tick (reset it when the topology changes).
struct PlannerState {
  geo::TriangleIndex hint = geo::kNoTriangle;  ///< last tick's active triangle
  paths::PathCursor cursor;
};

enum class PlanStatus : std::uint8_t {
  kOk = 0,
  kOutsidePatch,  ///< the path point lies outside the patch: clamped to the rim (pose valid)
  kNonFinite,     ///< a NaN/Inf time or geometry: no pose
  kNoPatch,       ///< the view is incomplete: no pose
};
[[nodiscard]] std::string_view to_string(PlanStatus status);

/// One planned point.
struct Plan {
  geo::Pose desired;                            ///< Σd, base frame
  /// Σd's twist from the path's progress, ṗ_d = T_p ḃ + ḋ n + d ṅ and ω_d = n × ṅ (the turn of
  /// the tool axis; the tangent's turn about it is left out), plus the surface's own velocity
  /// Σ bᵢ vᵢ when PlanOptions gives vertex velocities. Zero when the point is clamped onto the
  /// rim or the rate is not finite (a canonical triangle degenerate in the task's space).
  geo::Vec3 velocity = geo::Vec3::Zero();          ///< [m/s], base frame
  geo::Vec3 angular_velocity = geo::Vec3::Zero();  ///< [rad/s], base frame
  geo::Vec2 canonical = geo::Vec2::Zero();      ///< p(t) in the task's space (before clamping)
  geo::Vec3 surface_point = geo::Vec3::Zero();  ///< the mapped point on the (curved) surface
  geo::Vec3 normal = geo::Vec3::UnitZ();        ///< shaded unit outward normal
  double offset_m = 0.0;                        ///< total normal offset used
  geo::TriangleIndex triangle = geo::kNoTriangle;
  geo::LookupPath lookup = geo::LookupPath::kWalk;
  bool path_finished = false;  ///< a non-looping path is past its end (point held at the end)
};

/// How the planner reads the snapshot's surface.
struct PlanOptions {
  /// The physical point on the Phong-curved triangle (geo::curved_surface_position) rather than
  /// the flat one of eq. (7), Σ bᵢ pᵢ, which lies inside a convex surface by the sagitta.
  bool curved_surface = true;
  /// Latency compensation: per-vertex velocities of the snapshot's surface (null: none) and how
  /// far ahead of its capture to predict it [s]. The point becomes r + extrapolate_s·Σ bᵢ vᵢ and
  /// the surface's motion Σ bᵢ vᵢ joins Plan::velocity.
  const geo::Vec3* vertex_velocity = nullptr;
  double extrapolate_s = 0.0;
  /// A second velocity field for pressing (null: vertex_velocity throughout). It takes over as
  /// the planned offset falls from pressing_blend_m to 0, linearly (0: at once below 0).
  const geo::Vec3* vertex_velocity_pressing = nullptr;
  double pressing_blend_m = 0.0;
};

/// Plans Σd at path time `t_s` [s] on the patch `view` (complete and validated).
/// kOk and kOutsidePatch fill `out`; other statuses leave it unchanged.
/// @note real-time safe
[[nodiscard]] PlanStatus plan(const geo::PatchView& view, const Task& task, double t_s,
                              PlannerState& state, Plan& out, const PlanOptions& options = {});

}  // namespace imp::control
