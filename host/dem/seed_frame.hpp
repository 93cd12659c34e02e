// The DEM's seed axis over a tracking session by projection from frame to frame. SurfacePatch
// uses it for the SCS axis and as the fallback of its material-anchored (Kabsch) DCS axis: a
// projected axis picks up the holonomy of the seed normal's path (2π(1 − cos α) per coning cycle
// of half-angle α) and random-walks under normal noise, which the Kabsch fit does not.
//
// First frame: the configured reference direction (default: robot base +x) projected onto the
// tangent plane at the seed. Every later frame: the previous frame's seed axis projected onto the
// new tangent plane. Projection (rather than re-projecting the fixed reference each frame) keeps
// the axis attached to the surface when the seed normal swings towards the reference direction.
#pragma once

#include <Eigen/Core>

#include "host/dem/discrete_exponential_map.hpp"

namespace imp::dem {

class SeedAxisCarrier {
 public:
  /// @param reference_direction the first frame's axis before projection (any length > 0).
  explicit SeedAxisCarrier(const Vec3& reference_direction = Vec3::UnitX())
      : reference_(reference_direction) {}

  /// The unit seed axis for a frame whose seed normal is `seed_normal` (unit), written to
  /// `x_axis`. Returns kBadSeedAxis, and leaves the carried axis unchanged, when the direction
  /// to project is within ~6° of the normal (|projection| < 0.1) or anything is non-finite.
  /// @note real-time safe
  [[nodiscard]] DemStatus advance(const Vec3& seed_normal, Vec3& x_axis);

  /// Forgets the carried axis: the next advance() starts again from the reference direction.
  void reset() { started_ = false; }

  [[nodiscard]] bool started() const { return started_; }
  /// The axis returned by the last successful advance().
  [[nodiscard]] const Vec3& axis() const { return axis_; }
  [[nodiscard]] const Vec3& reference_direction() const { return reference_; }

 private:
  Vec3 reference_;
  Vec3 axis_ = Vec3::UnitX();
  bool started_ = false;
};

}  // namespace imp::dem
