// Paths in a canonical space (SCS or DCS), sampled by time (paper Sec. IV-C: "planning of the
// interaction trajectory is then possible by sampling the paths at proper time steps").
//
// A path is a fixed-capacity sequence of line and arc segments, each with a duration and a
// normal offset at its start and end (interpolated linearly in time), so circles and arcs are
// sampled exactly and polylines (demonstrations, planner output) need no conversion. Builders
// for the usual shapes are in path_builders.hpp; they run at configuration time.
//
// Units: metres, seconds, radians. Canonical coordinates are normal coordinates of the surface,
// so a speed in m/s here is a speed along the surface (geodesic) in DCS.
#pragma once

#include <array>
#include <cstdint>

#include "protocol/capacities.hpp"
#include "shared/geometry/mesh_model.hpp"

namespace imp::paths {

using geo::Vec2;

inline constexpr std::size_t kMaxSegments = proto::kMaxPathSegments;

enum class SegmentKind : std::uint8_t { kLine = 0, kArc = 1 };

struct Segment {
  SegmentKind kind = SegmentKind::kLine;
  Vec2 a = Vec2::Zero();   ///< line: start point; arc: centre
  Vec2 b = Vec2::Zero();   ///< line: end point; arc: unused
  double radius_m = 0.0;   ///< arc radius
  double angle0_rad = 0.0; ///< arc start angle (from the canonical x-axis, counter-clockwise)
  double sweep_rad = 0.0;  ///< arc signed sweep: > 0 counter-clockwise
  double duration_s = 0.0; ///< > 0
  double offset0_m = 0.0;  ///< normal offset at the segment's start
  double offset1_m = 0.0;  ///< … and at its end

  [[nodiscard]] Vec2 start() const;
  [[nodiscard]] Vec2 end() const;
  [[nodiscard]] double length_m() const;
};

struct Path {
  std::uint32_t segment_count = 0;
  bool loop = false;        ///< restart at the beginning after the last segment
  double duration_s = 0.0;  ///< sum of the segment durations
  std::array<Segment, kMaxSegments> segments{};
};

/// Remembers where the last sample was, so that monotonic sampling is O(1).
struct PathCursor {
  std::uint32_t segment = 0;
  double segment_start_s = 0.0;  ///< path time at which `segment` starts (within one lap)
};

struct PathSample {
  Vec2 point = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();  ///< d point / dt [m/s]
  double offset_m = 0.0;
  double offset_rate_m_per_s = 0.0;  ///< d offset_m / dt
  std::uint32_t segment = 0;
  bool finished = false;         ///< t is past the end of a non-looping path (point = end)
};

/// Samples the path at time t ≥ 0 [s] (t < 0 is treated as 0). @note real-time safe: O(1) for
/// monotonic t, O(segments) after a jump backwards.
[[nodiscard]] PathSample sample(const Path& path, double t_s, PathCursor& cursor);

/// A normal-offset profile added to the path's own offsets:
/// offset(t) = clamp(start + rate·max(0, t − delay), min, max). Constant when rate = 0.
/// (Fig. 12's contact task: from 0 down to −6 cm.)
struct OffsetProfile {
  double start_m = 0.0;
  double rate_m_per_s = 0.0;
  double delay_s = 0.0;
  double min_m = -0.10;
  double max_m = 0.10;

  [[nodiscard]] double at(double t_s) const;
  /// d at / dt: the rate while ramping, 0 before the delay and once clamped at min or max.
  [[nodiscard]] double rate_at(double t_s) const;
};

}  // namespace imp::paths
