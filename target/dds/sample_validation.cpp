#include "target/dds/sample_validation.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <utility>

#include "shared/dds/sample.hpp"
#include "shared/dds/signing.hpp"
#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::link {

namespace {

using R = RejectReason;
using proto::kMaxPatchTriangles;
using proto::kMaxPatchVertices;

bool finite(double v) {
  return std::isfinite(v);
}

template <std::size_t N>
bool all_finite(const double (&v)[N]) {
  return std::all_of(std::begin(v), std::end(v), [](double x) { return std::isfinite(x); });
}

R reason_of_codec(snapshot::CodecStatus s) {
  switch (s) {
    case snapshot::CodecStatus::kVersionMismatch:
      return R::kVersion;
    case snapshot::CodecStatus::kVertexCountOutOfRange:
      return R::kSize;
    case snapshot::CodecStatus::kNonFinite:
      return R::kNonFinite;
    case snapshot::CodecStatus::kBufferTooSmall:
      return R::kSize;
    default:
      return R::kQuantization;
  }
}

}  // namespace

std::string_view to_string(RejectReason reason) {
  switch (reason) {
    case R::kVersion:
      return "protocol version";
    case R::kCapacity:
      return "capacity mismatch";
    case R::kSession:
      return "session";
    case R::kNoTopology:
      return "no topology";
    case R::kSize:
      return "size";
    case R::kIndexOutOfRange:
      return "index out of range";
    case R::kNonFinite:
      return "non-finite value";
    case R::kDegenerate:
      return "degenerate triangle";
    case R::kMesh:
      return "mesh defect";
    case R::kSequenceBackwards:
      return "sequence backwards";
    case R::kTimestamp:
      return "implausible timestamp";
    case R::kQuantization:
      return "quantisation parameters";
    case R::kUnauthenticated:
      return "unauthenticated";
    case R::kBadTag:
      return "bad authentication tag";
    case R::kReplay:
      return "replay";
    case R::kBadPath:
      return "bad path";
    case R::kBadTaskParameter:
      return "bad task parameter";
    case R::kValueOutOfRange:
      return "value out of range";
    case R::kCount:
      break;
  }
  return "unknown";
}

RejectReason reason_of(geo::MeshError e) {
  switch (e) {
    case geo::MeshError::kVertexCountOutOfRange:
    case geo::MeshError::kTriangleCountOutOfRange:
    case geo::MeshError::kCountMismatch:
      return R::kSize;
    case geo::MeshError::kSeedOutOfRange:
    case geo::MeshError::kIndexOutOfRange:
      return R::kIndexOutOfRange;
    case geo::MeshError::kNonFinite:
      return R::kNonFinite;
    case geo::MeshError::kDegenerateScs:
    case geo::MeshError::kFoldedScs:
    case geo::MeshError::kDegeneratePhysical:
    case geo::MeshError::kDegenerateDcs:
    case geo::MeshError::kFoldedDcs:
      return R::kDegenerate;
    default:
      return R::kMesh;
  }
}

struct SampleValidator::Buffers {
  geo::PatchTopology topology[2];  // [active], [1 - active]: the candidate
  int active_topology = 0;
  proto::snapshot::Snapshot snapshot[2];
  geo::PatchState state[2];
  int active_snapshot = 0;
  ReceivedTask task[2];
  int active_task = 0;
};

SampleValidator::SampleValidator(ValidationConfig config)
    : config_(std::move(config)), b_(std::make_unique<Buffers>()) {
  if (config_.key) mac_ = std::make_unique<auth::HmacSha256>(*config_.key);
}

SampleValidator::~SampleValidator() = default;

const geo::PatchTopology& SampleValidator::topology() const {
  return b_->topology[b_->active_topology];
}
const proto::snapshot::Snapshot& SampleValidator::snapshot() const {
  return b_->snapshot[b_->active_snapshot];
}
const geo::PatchState& SampleValidator::state() const {
  return b_->state[b_->active_snapshot];
}
const ReceivedTask& SampleValidator::task() const {
  return b_->task[b_->active_task];
}

std::optional<RejectReason> SampleValidator::reject(RejectReason r) {
  ++rejected_[static_cast<std::size_t>(r)];
  return r;
}

// ---- topology ----

std::optional<RejectReason> SampleValidator::check_topology(const proto::dds::MeshTopology& s) {
  if (auto r = topology_reason(s)) return reject(*r);
  if (config_.key) (void)topology_replay_.accept(s.auth.counter);
  const bool new_session = !has_topology_ || topology().session_id != s.session_id;
  b_->active_topology = 1 - b_->active_topology;
  has_topology_ = true;
  if (new_session) {
    has_snapshot_in_session_ = false;
    last_sequence_ = 0;
    last_capture_ns_ = 0;
  }
  ++accepted_topologies_;
  return std::nullopt;
}

std::optional<RejectReason> SampleValidator::topology_reason(const proto::dds::MeshTopology& s) {
  if (s.protocol_version != proto::kProtocolVersion) return R::kVersion;
  if (s.max_vertices != kMaxPatchVertices || s.max_triangles != kMaxPatchTriangles) {
    return R::kCapacity;
  }
  if (s.session_id == 0) return R::kSession;
  const std::uint32_t nv = s.vertex_count;
  const std::uint32_t nt = s.triangle_count;
  if (nv < 3 || nv > kMaxPatchVertices || nt < 1 || nt > kMaxPatchTriangles) return R::kSize;
  const auto tri = dds::view(s.triangles);
  const auto uv = dds::view(s.uv_scs);
  const auto tan = dds::view(s.principal_tangent_scs);
  if (tri.size() != 3ULL * nt || uv.size() != 2ULL * nv || tan.size() != 2ULL * nt) {
    return R::kSize;
  }
  if (config_.key) {
    if (dds::is_unsigned(s.auth)) return R::kUnauthenticated;
    if (!dds::verify(*mac_, s)) return R::kBadTag;
    if (s.auth.counter <= topology_replay_.last()) return R::kReplay;
  }
  if (s.seed_vertex >= nv) return R::kIndexOutOfRange;
  for (std::uint16_t i : tri) {
    if (i >= nv) return R::kIndexOutOfRange;
  }
  for (double x : uv) {
    if (!finite(x)) return R::kNonFinite;
    if (std::abs(x) > config_.max_canonical_extent_m) return R::kValueOutOfRange;
  }
  for (double x : tan) {
    if (!finite(x)) return R::kNonFinite;
  }
  geo::PatchTopology& t = b_->topology[1 - b_->active_topology];
  t.session_id = s.session_id;
  t.vertex_count = nv;
  t.triangle_count = nt;
  t.seed_vertex = s.seed_vertex;
  for (std::uint32_t k = 0; k < nt; ++k) {
    t.triangles[k] = {tri[3 * k], tri[3 * k + 1], tri[3 * k + 2]};
    t.principal_tangent_scs[k] = geo::Vec2(tan[2 * k], tan[2 * k + 1]);
  }
  for (std::uint32_t v = 0; v < nv; ++v)
    t.uv_scs[v] = geo::Vec2(uv[2 * v], uv[2 * v + 1]);
  const geo::Validation val = geo::validate_topology(t);
  if (!val.ok()) return reason_of(val.error);
  return std::nullopt;
}

// ---- snapshot ----

std::optional<RejectReason> SampleValidator::check_snapshot(const proto::dds::MeshSnapshot& s,
                                                            std::int64_t receive_time_ns) {
  if (auto r = snapshot_reason(s, receive_time_ns)) return reject(*r);
  b_->active_snapshot = 1 - b_->active_snapshot;
  has_snapshot_in_session_ = true;
  last_sequence_ = s.sequence_number;
  last_capture_ns_ = s.capture_time_ns;
  ++accepted_snapshots_;
  return std::nullopt;
}

std::optional<RejectReason> SampleValidator::snapshot_reason(const proto::dds::MeshSnapshot& s,
                                                             std::int64_t receive_time_ns) {
  if (!has_topology_) return R::kNoTopology;
  if (s.protocol_version != proto::kProtocolVersion) return R::kVersion;
  const geo::PatchTopology& t = topology();
  if (s.session_id == 0 || s.session_id != t.session_id) return R::kSession;
  const auto bytes = dds::view(s.vertices);
  if (s.vertex_count != t.vertex_count || s.vertex_count > kMaxPatchVertices ||
      bytes.size() != s.vertex_count * sizeof(proto::snapshot::QuantizedVertex)) {
    return R::kSize;
  }
  if (config_.key) {
    if (dds::is_unsigned(s.auth)) return R::kUnauthenticated;
    if (!dds::verify(*mac_, s)) return R::kBadTag;
  }
  if (has_snapshot_in_session_ && s.sequence_number <= last_sequence_) {
    return R::kSequenceBackwards;
  }
  if (!all_finite(s.position_origin_m) || !all_finite(s.position_scale_m) ||
      !all_finite(s.uv_origin_m) || !all_finite(s.uv_scale_m) ||
      !std::isfinite(s.visible_fraction) || !std::isfinite(s.residual_m)) {
    return R::kNonFinite;
  }
  const std::int64_t latency = s.publish_time_ns - s.capture_time_ns;
  if (s.capture_time_ns <= 0 || latency < 0 || latency > config_.max_pipeline_latency_ns) {
    return R::kTimestamp;
  }
  if (has_snapshot_in_session_ && s.capture_time_ns < last_capture_ns_) return R::kTimestamp;
  if (config_.max_clock_offset_ns > 0) {
    const std::int64_t offset = receive_time_ns - s.publish_time_ns;
    if (offset > config_.max_clock_offset_ns || offset < -config_.max_clock_offset_ns) {
      return R::kTimestamp;
    }
  }
  proto::snapshot::Snapshot& snap = b_->snapshot[1 - b_->active_snapshot];
  proto::snapshot::SnapshotHeader& h = snap.header;
  h.magic = proto::snapshot::kMagic;
  h.protocol_version = s.protocol_version;
  h.flags = 0;
  h.session_id = s.session_id;
  h.sequence = s.sequence_number;
  h.capture_time_ns = s.capture_time_ns;
  h.publish_time_ns = s.publish_time_ns;
  h.vertex_count = s.vertex_count;
  h.visible_fraction = s.visible_fraction;
  h.residual_m = s.residual_m;
  h.reserved = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    h.position_origin_m[k] = s.position_origin_m[k];
    h.position_scale_m[k] = s.position_scale_m[k];
  }
  for (std::size_t k = 0; k < 2; ++k) {
    h.uv_origin_m[k] = s.uv_origin_m[k];
    h.uv_scale_m[k] = s.uv_scale_m[k];
  }
  if (const auto c = snapshot::check_header(h); c != snapshot::CodecStatus::kOk) {
    return reason_of_codec(c);
  }
  std::memcpy(snap.vertices.data(), bytes.data(), bytes.size());
  geo::PatchState& state = b_->state[1 - b_->active_snapshot];
  if (const auto c = snapshot::decode(snap, state); c != snapshot::CodecStatus::kOk) {
    return reason_of_codec(c);
  }
  const geo::Validation val = geo::validate_state(t, state);
  if (!val.ok()) return reason_of(val.error);
  return std::nullopt;
}

// ---- task ----

std::optional<RejectReason> SampleValidator::check_task(const proto::dds::Task& s) {
  if (auto r = task_reason(s)) return reject(*r);
  if (config_.key) (void)task_replay_.accept(s.auth.counter);
  b_->active_task = 1 - b_->active_task;
  ++accepted_tasks_;
  return std::nullopt;
}

std::optional<RejectReason> SampleValidator::task_reason(const proto::dds::Task& s) {
  if (s.protocol_version != proto::kProtocolVersion) return R::kVersion;
  const auto segs = dds::view(s.segments);
  if (segs.size() > proto::kMaxPathSegments) return R::kSize;
  if (segs.empty()) return R::kBadPath;
  if (s.keep_out._length > proto::kMaxKeepOutPolygons) return R::kSize;
  if (config_.key) {
    if (dds::is_unsigned(s.auth)) return R::kUnauthenticated;
    if (!dds::verify(*mac_, s)) return R::kBadTag;
    if (s.auth.counter <= task_replay_.last()) return R::kReplay;
  }
  if (s.task_id == 0 || s.space > 1 || s.tangent_group > 1) return R::kBadTaskParameter;
  if (!finite(s.max_contact_force_n) || !finite(s.max_speed_m_per_s) || !finite(s.spin_rad)) {
    return R::kNonFinite;
  }
  if (s.max_contact_force_n <= 0.0 || s.max_speed_m_per_s <= 0.0) return R::kBadTaskParameter;
  const double speed_limit = std::min(s.max_speed_m_per_s, config_.max_path_speed_m_per_s);
  const double extent = config_.max_canonical_extent_m;
  constexpr double kMaxSweep = 1000.0 * std::numbers::pi;

  ReceivedTask& out = b_->task[1 - b_->active_task];
  paths::Path& path = out.task.path;
  double total = 0.0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const proto::dds::PathSegment& g = segs[i];
    if (g.kind > 1) return R::kBadPath;
    if (!all_finite(g.a) || !all_finite(g.b) || !finite(g.radius_m) || !finite(g.angle0_rad) ||
        !finite(g.sweep_rad) || !finite(g.duration_s) || !finite(g.offset0_m) ||
        !finite(g.offset1_m)) {
      return R::kNonFinite;
    }
    if (g.duration_s <= 0.0 || g.duration_s > config_.max_segment_duration_s) return R::kBadPath;
    for (double x : {g.a[0], g.a[1], g.b[0], g.b[1], g.radius_m}) {
      if (std::abs(x) > extent) return R::kValueOutOfRange;
    }
    if (std::abs(g.offset0_m) > config_.max_offset_m ||
        std::abs(g.offset1_m) > config_.max_offset_m || std::abs(g.sweep_rad) > kMaxSweep ||
        std::abs(g.angle0_rad) > kMaxSweep) {
      return R::kValueOutOfRange;
    }
    paths::Segment& seg = path.segments[i];
    seg.kind = g.kind == 0 ? paths::SegmentKind::kLine : paths::SegmentKind::kArc;
    if (seg.kind == paths::SegmentKind::kArc && g.radius_m <= 0.0) return R::kBadPath;
    seg.a = geo::Vec2(g.a[0], g.a[1]);
    seg.b = geo::Vec2(g.b[0], g.b[1]);
    seg.radius_m = g.radius_m;
    seg.angle0_rad = g.angle0_rad;
    seg.sweep_rad = g.sweep_rad;
    seg.duration_s = g.duration_s;
    seg.offset0_m = g.offset0_m;
    seg.offset1_m = g.offset1_m;
    if (seg.length_m() > speed_limit * g.duration_s * (1.0 + 1e-9)) return R::kBadPath;
    total += g.duration_s;
  }
  path.segment_count = static_cast<std::uint32_t>(segs.size());
  path.loop = s.loop;
  path.duration_s = total;

  paths::OffsetProfile& op = out.task.offset;
  op.start_m = s.offset_start_m;
  op.rate_m_per_s = s.offset_rate_m_per_s;
  op.delay_s = s.offset_delay_s;
  op.min_m = s.offset_min_m;
  op.max_m = s.offset_max_m;
  for (double x : {op.start_m, op.rate_m_per_s, op.delay_s, op.min_m, op.max_m}) {
    if (!finite(x)) return R::kNonFinite;
  }
  if (op.min_m > op.max_m || op.delay_s < 0.0 || std::abs(op.min_m) > config_.max_offset_m ||
      std::abs(op.max_m) > config_.max_offset_m || std::abs(op.start_m) > config_.max_offset_m ||
      std::abs(op.rate_m_per_s) > speed_limit) {
    return R::kBadTaskParameter;
  }
  control::StiffnessGains& gains = out.task.gains;
  const auto load = [](const double(&v)[3], Eigen::Vector3d& dst, double max) {
    for (double x : v) {
      if (!std::isfinite(x)) return std::optional<R>(R::kNonFinite);
      if (x < 0.0 || x > max) return std::optional<R>(R::kBadTaskParameter);
    }
    dst = Eigen::Vector3d(v[0], v[1], v[2]);
    return std::optional<R>();
  };
  if (auto r = load(s.k_translation_n_per_m, gains.k_translation_n_per_m,
                    config_.max_translational_stiffness)) {
    return r;
  }
  if (auto r = load(s.k_rotation_nm_per_rad, gains.k_rotation_nm_per_rad,
                    config_.max_rotational_stiffness)) {
    return r;
  }
  if (auto r =
          load(s.d_translation_n_s_per_m, gains.d_translation_n_s_per_m, config_.max_damping)) {
    return r;
  }
  if (auto r =
          load(s.d_rotation_nm_s_per_rad, gains.d_rotation_nm_s_per_rad, config_.max_damping)) {
    return r;
  }
  for (const proto::dds::KeepOutPolygon& poly : dds::view(s.keep_out)) {
    const auto xy = dds::view(poly.xy);
    if (xy.size() % 2 != 0 || xy.size() < 6 || xy.size() > proto::dds::kMaxKeepOutCoordinates) {
      return R::kBadTaskParameter;
    }
    for (double x : xy) {
      if (!finite(x)) return R::kNonFinite;
      if (std::abs(x) > extent) return R::kValueOutOfRange;
    }
  }
  out.task.space = s.space == 0 ? geo::Space::kScs : geo::Space::kDcs;
  out.task.group =
      s.tangent_group == 0 ? geo::TangentGroup::kAxisAligned : geo::TangentGroup::kPrincipal;
  out.task.spin_rad = s.spin_rad;
  out.task_id = s.task_id;
  out.max_contact_force_n = s.max_contact_force_n;
  out.max_speed_m_per_s = s.max_speed_m_per_s;
  return std::nullopt;
}

}  // namespace imp::link
