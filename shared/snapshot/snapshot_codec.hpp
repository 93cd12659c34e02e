// Encoding and decoding of the compact mesh snapshot (protocol/snapshot/snapshot_layout.hpp).
//
// encode() (host) quantises a geo::PatchState: positions in the patch's axis-aligned bounding
// box, unit normals by the octahedral map (Meyer et al. 2010, "On floating-point normal
// vectors"; each normal takes the best of the four neighbouring codes), DCS uv in its bounding
// box. decode() (target, off the control thread) validates the header and restores a
// geo::PatchState with exactly unit normals.
//
// Error bounds (tests/shared/snapshot/ proves them, at the limits):
//   position  ≤ √3/2 · max(position_scale_m) ≤ 48.9 µm for extents up to kMaxPositionExtentM
//   normal    ≤ 0.005° (measured worst case about 0.0021°, at the octahedron's seams and poles)
//   uv        ≤ √2/2 · max(uv_scale_m) (1.1 µm for a ±5 cm DCS)
//
// Everything here is allocation-free, lock-free and exception-free. @note real-time safe
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "protocol/snapshot/snapshot_layout.hpp"
#include "shared/geometry/mesh_model.hpp"

namespace imp::snapshot {

using proto::snapshot::QuantizedVertex;
using proto::snapshot::Snapshot;
using proto::snapshot::SnapshotHeader;

enum class CodecStatus : std::uint8_t {
  kOk = 0,
  kBadMagic,               ///< the buffer is not a snapshot
  kVersionMismatch,        ///< protocol_version differs from proto::kProtocolVersion
  kVertexCountOutOfRange,  ///< vertex_count is 0 or above kMaxPatchVertices
  kNonFinite,              ///< a NaN/Inf position, normal, uv, origin, scale or quality value
  kZeroNormal,             ///< a normal of (near) zero length cannot be encoded
  kPositionRangeTooLarge,  ///< a bounding-box axis beyond kMaxPositionExtentM (or a bad scale)
  kUvRangeTooLarge,        ///< a DCS axis beyond kMaxUvExtentM (or a bad scale)
  kBadQuality,             ///< visible_fraction outside [0, 1] or a negative residual
  kBufferTooSmall,         ///< to_bytes/from_bytes: fewer bytes than wire_size(vertex_count)
};

[[nodiscard]] std::string_view to_string(CodecStatus status);

/// The header fields that do not come from the state.
struct SnapshotInfo {
  std::uint64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;
  std::int64_t publish_time_ns = 0;
  double visible_fraction = 1.0;  ///< [0, 1]
  double residual_m = 0.0;        ///< ≥ 0 [m]
};

/// Quantises `state` into `out` (header and the first state.vertex_count vertices; the rest of
/// out.vertices is left as it was). `out` is untouched when the status is not kOk.
/// @note real-time safe
[[nodiscard]] CodecStatus encode(const geo::PatchState& state, const SnapshotInfo& info,
                                 Snapshot& out);

/// Validates `in`'s header (magic, version, count, finite origins, positive finite scales within
/// the extents, quality) and restores positions, unit normals and DCS uv into `state`.
/// `state` is untouched when the status is not kOk.
/// @note real-time safe
[[nodiscard]] CodecStatus decode(const Snapshot& in, geo::PatchState& state);

/// Header validation alone (what decode() checks before touching any vertex).
/// @note real-time safe
[[nodiscard]] CodecStatus check_header(const SnapshotHeader& header);

/// Copies the first wire_size(vertex_count) bytes of `in` into `bytes`; returns the number of
/// bytes written, 0 when `bytes` is too small or the vertex count is out of range.
/// @note real-time safe
[[nodiscard]] std::size_t to_bytes(const Snapshot& in, std::span<std::byte> bytes);

/// Restores a snapshot from wire bytes and checks its header (vertices beyond vertex_count
/// are left as they were). @note real-time safe
[[nodiscard]] CodecStatus from_bytes(std::span<const std::byte> bytes, Snapshot& out);

// ---- the octahedral normal code, exposed for tests and for other compact formats ----

/// Encodes a non-zero vector's direction into two 16-bit codes, choosing among the four codes
/// around the continuous octahedral point the one that decodes closest to the direction.
[[nodiscard]] std::array<std::uint16_t, 2> encode_octahedral(const Eigen::Vector3d& n);
/// Decodes two 16-bit codes into a unit vector.
[[nodiscard]] Eigen::Vector3d decode_octahedral(const std::array<std::uint16_t, 2>& code);

}  // namespace imp::snapshot
