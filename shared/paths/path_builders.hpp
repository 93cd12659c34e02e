// Builders of canonical-space paths, run at configuration time (they may be slow; they never
// allocate beyond the fixed-capacity Path they fill, except the keep-out planner's scratch).
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "shared/paths/path.hpp"

namespace imp::paths {

enum class PathError : std::uint8_t {
  kOk = 0,
  kBadParameter,      ///< non-finite, non-positive speed/radius, empty input…
  kTooManySegments,   ///< more than kMaxSegments
  kNonConvexRegion,   ///< raster region must be convex
  kEndpointInKeepOut, ///< start or goal inside a keep-out polygon
  kNoPath,            ///< the keep-outs separate start and goal
};

[[nodiscard]] std::string_view to_string(PathError e);

/// A full circle of `radius` about `center` starting at `start_angle` (from the x-axis), at
/// constant speed; counter-clockwise unless `clockwise`. Loops.
[[nodiscard]] PathError build_circle(Vec2 center, double radius_m, double speed_m_s,
                                     double start_angle_rad, bool clockwise, double offset_m,
                                     Path& out);

/// The paper's "combined" path (Fig. 7): a circle of `radius` about `center` and meridian
/// segments through the centre at the given azimuths in [0, π). From the circle point at the
/// first azimuth the path crosses the centre to the opposite point, follows the circle
/// counter-clockwise to the next meridian's far end, crosses back, and so on, closing the loop
/// on the circle. Constant speed. Loops.
[[nodiscard]] PathError build_combined(Vec2 center, double radius_m,
                                       std::span<const double> meridian_azimuths_rad,
                                       double speed_m_s, double offset_m, Path& out);

/// An Archimedean spiral from radius r0 to r1 over `turns` turns, as a polyline with
/// `segments_per_turn` chords, constant speed. Does not loop.
[[nodiscard]] PathError build_spiral(Vec2 center, double r0_m, double r1_m, double turns,
                                     double speed_m_s, double offset_m, Path& out,
                                     int segments_per_turn = 256);

/// Boustrophedon coverage of a convex polygon (counter-clockwise or clockwise vertices): lines
/// parallel to the x-axis `spacing` apart, joined at alternate ends; for cleaning and bathing.
[[nodiscard]] PathError build_raster(std::span<const Vec2> convex_polygon, double spacing_m,
                                     double speed_m_s, double offset_m, Path& out);

/// A polyline through `points` with one speed per segment (or one speed for all when
/// speeds.size() == 1). Does not loop unless `loop` (then it closes back to the first point).
[[nodiscard]] PathError build_polyline(std::span<const Vec2> points,
                                       std::span<const double> speeds_m_s, double offset_m,
                                       bool loop, Path& out);

/// A polyline with a time and an offset per point (a recorded demonstration): segment i runs
/// from point i to i+1 in times[i+1] − times[i] seconds (non-increasing times are an error).
[[nodiscard]] PathError build_timed_polyline(std::span<const Vec2> points,
                                             std::span<const double> times_s,
                                             std::span<const double> offsets_m, Path& out);

/// A simple polygon (either orientation) that the path must not enter.
using Polygon = std::vector<Vec2>;

/// Shortest path from start to goal that keeps `clearance` away from every keep-out polygon
/// (the paper's "areas to be avoided"): a visibility graph over the polygons' vertices pushed
/// out by the clearance, searched with Dijkstra. Output: the waypoints, start and goal included.
[[nodiscard]] PathError plan_around_keepouts(Vec2 start, Vec2 goal,
                                             std::span<const Polygon> keepouts, double clearance_m,
                                             std::vector<Vec2>& waypoints);

/// True when p is strictly inside the polygon (even-odd rule).
[[nodiscard]] bool inside_polygon(std::span<const Vec2> polygon, const Vec2& p);

/// True when segments [a, b] and [c, d] share a point.
[[nodiscard]] bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

}  // namespace imp::paths
