// Wire layout of the compact mesh snapshot (DESIGN.md section 4, `MeshSnapshot`): what the host
// sends at camera rate and the target decodes off its control thread.
//
// A fixed-capacity, trivially copyable struct whose in-memory layout *is* the wire layout
// (little-endian, IEEE-754, no implicit padding — checked below): a 136-byte header followed by
// `vertex_count` 14-byte quantised vertices. Only the first wire_size(vertex_count) bytes need
// to travel.
//
// Per vertex (14 bytes, DESIGN.md asks ≤ 16):
//   position  3 × u16  in the patch's axis-aligned bounding box (robot base frame):
//                      p = position_origin_m + q · position_scale_m, per axis
//   normal    2 × u16  octahedral encoding of the unit vertex normal (base frame), each
//                      component mapped from [−1, 1] to [0, 65535]
//   uv        2 × u16  DCS coordinates: uv = uv_origin_m + q · uv_scale_m, per axis
// Quantisation error bounds (shared/snapshot/snapshot_codec.hpp, proved by its tests):
//   position ≤ √3/2 · scale ≤ 0.05 mm as long as every axis of the patch's bounding box is at
//   most kMaxPositionExtentM; normal ≤ 0.005°; uv ≤ √2/2 · uv_scale.
//
// No code here: encode/decode live in shared/snapshot/ (compiled by host and target).
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "protocol/capacities.hpp"

namespace imp::proto::snapshot {

/// "IMPS" read as a little-endian u32: identifies a snapshot buffer.
inline constexpr std::uint32_t kMagic = 0x53504D49u;

/// Largest accepted bounding-box extent per axis, for positions [m]. With 65 535 steps the
/// per-axis step is ≤ 3.7 m / 65 535 = 56.5 µm, so the worst-case 3-D rounding error is
/// √3/2 · 56.5 µm = 48.9 µm ≤ 0.05 mm.
inline constexpr double kMaxPositionExtentM = 3.7;
/// Largest accepted DCS extent per axis [m] (a canonical space is about the patch's size).
inline constexpr double kMaxUvExtentM = 3.7;
/// Smallest quantisation step used for a (nearly) flat axis, so that scales are never zero [m].
inline constexpr double kMinScaleM = 1e-9;
inline constexpr std::uint16_t kMaxCode = std::numeric_limits<std::uint16_t>::max();

struct SnapshotHeader {
  std::uint32_t magic = kMagic;
  std::uint16_t protocol_version = kProtocolVersion;
  std::uint16_t flags = 0;            ///< reserved, 0
  std::uint64_t session_id = 0;       ///< the tracking session (matches MeshTopology)
  std::uint64_t sequence = 0;         ///< per session, +1 per published snapshot
  std::int64_t capture_time_ns = 0;   ///< camera capture instant of the frame, run clock [ns]
  std::int64_t publish_time_ns = 0;   ///< host publication instant, same clock [ns]
  std::uint32_t vertex_count = 0;     ///< quantised vertices that follow (≤ kMaxPatchVertices)
  float visible_fraction = 0.0F;      ///< fraction of patch vertices seen by the camera [0, 1]
  float residual_m = 0.0F;            ///< RMS tracking residual (cloud to surface) [m]
  std::uint32_t reserved = 0;         ///< 0
  std::array<double, 3> position_origin_m{};  ///< bounding-box minimum corner, base frame [m]
  std::array<double, 3> position_scale_m{};   ///< metres per count, per axis
  std::array<double, 2> uv_origin_m{};        ///< DCS minimum corner [m]
  std::array<double, 2> uv_scale_m{};         ///< metres per count, per axis
};

struct QuantizedVertex {
  std::array<std::uint16_t, 3> position{};
  std::array<std::uint16_t, 2> normal{};  ///< octahedral
  std::array<std::uint16_t, 2> uv{};
};

struct Snapshot {
  SnapshotHeader header;
  std::array<QuantizedVertex, kMaxPatchVertices> vertices{};
};

/// Bytes on the wire for a snapshot of `vertex_count` vertices.
[[nodiscard]] constexpr std::size_t wire_size(std::size_t vertex_count) {
  return sizeof(SnapshotHeader) + vertex_count * sizeof(QuantizedVertex);
}

static_assert(std::endian::native == std::endian::little, "the wire layout is little-endian");
static_assert(std::numeric_limits<float>::is_iec559 && std::numeric_limits<double>::is_iec559);
static_assert(sizeof(QuantizedVertex) == 14, "14 bytes per vertex on the wire (≤ 16)");
static_assert(alignof(QuantizedVertex) == 2);
static_assert(sizeof(SnapshotHeader) == 136, "header layout changed: bump kProtocolVersion");
static_assert(offsetof(SnapshotHeader, session_id) == 8);
static_assert(offsetof(SnapshotHeader, capture_time_ns) == 24);
static_assert(offsetof(SnapshotHeader, vertex_count) == 40);
static_assert(offsetof(SnapshotHeader, visible_fraction) == 44);
static_assert(offsetof(SnapshotHeader, residual_m) == 48);
static_assert(offsetof(SnapshotHeader, position_origin_m) == 56);
static_assert(offsetof(SnapshotHeader, position_scale_m) == 80);
static_assert(offsetof(SnapshotHeader, uv_origin_m) == 104);
static_assert(offsetof(SnapshotHeader, uv_scale_m) == 120);
static_assert(offsetof(Snapshot, vertices) == sizeof(SnapshotHeader));
static_assert(sizeof(Snapshot) == wire_size(kMaxPatchVertices), "no padding anywhere");
static_assert(std::is_trivially_copyable_v<Snapshot> && std::is_standard_layout_v<Snapshot>);

}  // namespace imp::proto::snapshot
