// Compile-time capacities of every fixed-size buffer that crosses the host–target boundary.
//
// This is the one place they are set. The DDS IDL in protocol/dds/ mirrors them as bounded
// arrays, and a static_assert next to the generated types checks that both agree.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imp::proto {

/// Wire protocol version. Bump on any change of a message layout or meaning.
inline constexpr std::uint16_t kProtocolVersion = 1;

/// Maximum number of vertices of the tracked surface patch.
inline constexpr std::size_t kMaxPatchVertices = 4096;
/// Maximum number of triangles of the tracked surface patch.
inline constexpr std::size_t kMaxPatchTriangles = 8192;
/// Maximum number of actuated joints of the arm.
inline constexpr std::size_t kMaxJoints = 8;
/// Maximum number of segments of a canonical-space path (a demonstration is a polyline).
inline constexpr std::size_t kMaxPathSegments = 4096;
/// Maximum number of keep-out polygons and of vertices per polygon in a task.
inline constexpr std::size_t kMaxKeepOutPolygons = 16;
inline constexpr std::size_t kMaxKeepOutVertices = 32;

static_assert(kMaxPatchVertices <= 65535, "vertex indices are 16-bit on the wire");
static_assert(kMaxPatchTriangles <= 2 * kMaxPatchVertices + 64,
              "a planar triangulation has at most about twice as many triangles as vertices");

}  // namespace imp::proto
