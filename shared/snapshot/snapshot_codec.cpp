#include "shared/snapshot/snapshot_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace imp::snapshot {

using proto::snapshot::kMagic;
using proto::snapshot::kMaxCode;
using proto::snapshot::kMaxPositionExtentM;
using proto::snapshot::kMaxUvExtentM;
using proto::snapshot::kMinScaleM;
using proto::snapshot::wire_size;

std::string_view to_string(CodecStatus status) {
  switch (status) {
    case CodecStatus::kOk:
      return "ok";
    case CodecStatus::kBadMagic:
      return "not a snapshot (bad magic)";
    case CodecStatus::kVersionMismatch:
      return "protocol version mismatch";
    case CodecStatus::kVertexCountOutOfRange:
      return "vertex count out of range";
    case CodecStatus::kNonFinite:
      return "non-finite value";
    case CodecStatus::kZeroNormal:
      return "zero-length normal";
    case CodecStatus::kPositionRangeTooLarge:
      return "position bounding box too large or bad position scale";
    case CodecStatus::kUvRangeTooLarge:
      return "DCS bounding box too large or bad uv scale";
    case CodecStatus::kBadQuality:
      return "visible fraction outside [0, 1] or negative residual";
    case CodecStatus::kBufferTooSmall:
      return "buffer smaller than the snapshot's wire size";
  }
  return "unknown codec status";
}

namespace {

constexpr double kCodes = static_cast<double>(kMaxCode);
/// Relative slack on the extent limits, for scales computed as extent / 65535 and read back.
constexpr double kExtentSlack = 1.0 + 1e-12;

double sign_not_zero(double x) { return x < 0.0 ? -1.0 : 1.0; }

std::uint16_t quantize(double x, double origin, double scale) {
  const double q = std::round((x - origin) / scale);
  return static_cast<std::uint16_t>(std::clamp(q, 0.0, kCodes));
}

/// Origin and per-count scale of one axis whose values span [lo, hi].
void axis_range(double lo, double hi, double& origin, double& scale) {
  origin = lo;
  scale = std::max((hi - lo) / kCodes, kMinScaleM);
}

bool scale_ok(double scale, double max_extent) {
  return std::isfinite(scale) && scale >= kMinScaleM * (1.0 - 1e-12) &&
         scale * kCodes <= max_extent * kExtentSlack;
}

}  // namespace

std::array<std::uint16_t, 2> encode_octahedral(const Eigen::Vector3d& n) {
  const double l1 = std::abs(n.x()) + std::abs(n.y()) + std::abs(n.z());
  double px = n.x() / l1;
  double py = n.y() / l1;
  if (n.z() < 0.0) {
    const double fx = (1.0 - std::abs(py)) * sign_not_zero(px);
    const double fy = (1.0 - std::abs(px)) * sign_not_zero(py);
    px = fx;
    py = fy;
  }
  const double cx = (px + 1.0) * 0.5 * kCodes;
  const double cy = (py + 1.0) * 0.5 * kCodes;
  const Eigen::Vector3d unit = n / n.norm();
  std::array<std::uint16_t, 2> best{};
  double best_dot = -2.0;
  for (int i = 0; i < 4; ++i) {
    const double qx = std::clamp((i & 1) ? std::ceil(cx) : std::floor(cx), 0.0, kCodes);
    const double qy = std::clamp((i & 2) ? std::ceil(cy) : std::floor(cy), 0.0, kCodes);
    const std::array<std::uint16_t, 2> code{static_cast<std::uint16_t>(qx),
                                            static_cast<std::uint16_t>(qy)};
    const double dot = decode_octahedral(code).dot(unit);
    if (dot > best_dot) {
      best_dot = dot;
      best = code;
    }
  }
  return best;
}

Eigen::Vector3d decode_octahedral(const std::array<std::uint16_t, 2>& code) {
  const double px = code[0] / kCodes * 2.0 - 1.0;
  const double py = code[1] / kCodes * 2.0 - 1.0;
  Eigen::Vector3d v(px, py, 1.0 - std::abs(px) - std::abs(py));
  if (v.z() < 0.0) {
    const double fx = (1.0 - std::abs(py)) * sign_not_zero(px);
    const double fy = (1.0 - std::abs(px)) * sign_not_zero(py);
    v.x() = fx;
    v.y() = fy;
  }
  return v.normalized();
}

CodecStatus check_header(const SnapshotHeader& h) {
  if (h.magic != kMagic) return CodecStatus::kBadMagic;
  if (h.protocol_version != proto::kProtocolVersion) return CodecStatus::kVersionMismatch;
  if (h.vertex_count == 0 || h.vertex_count > proto::kMaxPatchVertices) {
    return CodecStatus::kVertexCountOutOfRange;
  }
  for (const double o : h.position_origin_m) {
    if (!std::isfinite(o)) return CodecStatus::kNonFinite;
  }
  for (const double o : h.uv_origin_m) {
    if (!std::isfinite(o)) return CodecStatus::kNonFinite;
  }
  if (!std::isfinite(h.visible_fraction) || !std::isfinite(h.residual_m)) {
    return CodecStatus::kNonFinite;
  }
  for (const double s : h.position_scale_m) {
    if (!scale_ok(s, kMaxPositionExtentM)) return CodecStatus::kPositionRangeTooLarge;
  }
  for (const double s : h.uv_scale_m) {
    if (!scale_ok(s, kMaxUvExtentM)) return CodecStatus::kUvRangeTooLarge;
  }
  if (!(h.visible_fraction >= 0.0F && h.visible_fraction <= 1.0F) || !(h.residual_m >= 0.0F)) {
    return CodecStatus::kBadQuality;
  }
  return CodecStatus::kOk;
}

CodecStatus encode(const geo::PatchState& state, const SnapshotInfo& info, Snapshot& out) {
  const std::uint32_t n = state.vertex_count;
  if (n == 0 || n > proto::kMaxPatchVertices) return CodecStatus::kVertexCountOutOfRange;
  if (!std::isfinite(info.visible_fraction) || !std::isfinite(info.residual_m)) {
    return CodecStatus::kNonFinite;
  }
  if (!(info.visible_fraction >= 0.0 && info.visible_fraction <= 1.0) ||
      !(info.residual_m >= 0.0)) {
    return CodecStatus::kBadQuality;
  }
  Eigen::Vector3d p_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d p_hi = -p_lo;
  Eigen::Vector2d uv_lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d uv_hi = -uv_lo;
  for (std::uint32_t v = 0; v < n; ++v) {
    const auto& p = state.position[v];
    const auto& nn = state.normal[v];
    const auto& uv = state.uv_dcs[v];
    if (!p.allFinite() || !nn.allFinite() || !uv.allFinite()) return CodecStatus::kNonFinite;
    if (!(nn.norm() > 1e-9)) return CodecStatus::kZeroNormal;
    p_lo = p_lo.cwiseMin(p);
    p_hi = p_hi.cwiseMax(p);
    uv_lo = uv_lo.cwiseMin(uv);
    uv_hi = uv_hi.cwiseMax(uv);
  }
  if (((p_hi - p_lo).array() > kMaxPositionExtentM).any()) {
    return CodecStatus::kPositionRangeTooLarge;
  }
  if (((uv_hi - uv_lo).array() > kMaxUvExtentM).any()) return CodecStatus::kUvRangeTooLarge;

  SnapshotHeader& h = out.header;
  h = SnapshotHeader{};
  h.session_id = info.session_id;
  h.sequence = info.sequence;
  h.capture_time_ns = info.capture_time_ns;
  h.publish_time_ns = info.publish_time_ns;
  h.vertex_count = n;
  h.visible_fraction = static_cast<float>(info.visible_fraction);
  h.residual_m = static_cast<float>(info.residual_m);
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    axis_range(p_lo[k], p_hi[k], h.position_origin_m[i], h.position_scale_m[i]);
  }
  for (int k = 0; k < 2; ++k) {
    const auto i = static_cast<std::size_t>(k);
    axis_range(uv_lo[k], uv_hi[k], h.uv_origin_m[i], h.uv_scale_m[i]);
  }
  for (std::uint32_t v = 0; v < n; ++v) {
    QuantizedVertex& q = out.vertices[v];
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k);
      q.position[i] = quantize(state.position[v][k], h.position_origin_m[i], h.position_scale_m[i]);
    }
    q.normal = encode_octahedral(state.normal[v]);
    for (int k = 0; k < 2; ++k) {
      const auto i = static_cast<std::size_t>(k);
      q.uv[i] = quantize(state.uv_dcs[v][k], h.uv_origin_m[i], h.uv_scale_m[i]);
    }
  }
  return CodecStatus::kOk;
}

CodecStatus decode(const Snapshot& in, geo::PatchState& state) {
  const SnapshotHeader& h = in.header;
  const CodecStatus status = check_header(h);
  if (status != CodecStatus::kOk) return status;
  for (std::uint32_t v = 0; v < h.vertex_count; ++v) {
    const QuantizedVertex& q = in.vertices[v];
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k);
      state.position[v][k] = h.position_origin_m[i] + q.position[i] * h.position_scale_m[i];
    }
    state.normal[v] = decode_octahedral(q.normal);
    for (int k = 0; k < 2; ++k) {
      const auto i = static_cast<std::size_t>(k);
      state.uv_dcs[v][k] = h.uv_origin_m[i] + q.uv[i] * h.uv_scale_m[i];
    }
  }
  state.vertex_count = h.vertex_count;
  return CodecStatus::kOk;
}

std::size_t to_bytes(const Snapshot& in, std::span<std::byte> bytes) {
  const std::uint32_t n = in.header.vertex_count;
  if (n == 0 || n > proto::kMaxPatchVertices) return 0;
  const std::size_t size = wire_size(n);
  if (bytes.size() < size) return 0;
  std::memcpy(bytes.data(), &in, size);
  return size;
}

CodecStatus from_bytes(std::span<const std::byte> bytes, Snapshot& out) {
  if (bytes.size() < sizeof(SnapshotHeader)) return CodecStatus::kBufferTooSmall;
  SnapshotHeader header;
  std::memcpy(&header, bytes.data(), sizeof(SnapshotHeader));
  const CodecStatus status = check_header(header);
  if (status != CodecStatus::kOk) return status;
  const std::size_t size = wire_size(header.vertex_count);
  if (bytes.size() < size) return CodecStatus::kBufferTooSmall;
  out.header = header;
  std::memcpy(static_cast<void*>(out.vertices.data()), bytes.data() + sizeof(SnapshotHeader),
              size - sizeof(SnapshotHeader));
  return CodecStatus::kOk;
}

}  // namespace imp::snapshot
