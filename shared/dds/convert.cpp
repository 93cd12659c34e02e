#include "shared/dds/convert.hpp"

#include <cstring>

#include "shared/dds/sample.hpp"

namespace imp::dds {

using proto::kMaxPatchTriangles;
using proto::kMaxPatchVertices;

void reserve_all(proto::dds::MeshTopology& s) {
  reserve(s.triangles, 3 * kMaxPatchTriangles);
  reserve(s.uv_scs, 2 * kMaxPatchVertices);
  reserve(s.principal_tangent_scs, 2 * kMaxPatchTriangles);
}

void reserve_all(proto::dds::MeshSnapshot& s) {
  reserve(s.vertices, static_cast<std::uint32_t>(proto::dds::kMaxSnapshotVertexBytes));
}

void reserve_all(proto::dds::Task& s) {
  reserve(s.segments, static_cast<std::uint32_t>(proto::kMaxPathSegments));
}

void reserve_all(proto::dds::CameraFrame& s) {
  reserve(s.depth, static_cast<std::uint32_t>(proto::dds::kMaxCameraPixels));
  reserve(s.bgr, static_cast<std::uint32_t>(proto::dds::kMaxCameraBgrBytes));
}

void to_sample(const geo::PatchTopology& t, proto::dds::MeshTopology& out) {
  reserve_all(out);
  out.protocol_version = proto::kProtocolVersion;
  out.session_id = t.session_id;
  out.vertex_count = t.vertex_count;
  out.triangle_count = t.triangle_count;
  out.seed_vertex = t.seed_vertex;
  out.max_vertices = static_cast<std::uint32_t>(kMaxPatchVertices);
  out.max_triangles = static_cast<std::uint32_t>(kMaxPatchTriangles);
  out.triangles._length = 3 * t.triangle_count;
  out.principal_tangent_scs._length = 2 * t.triangle_count;
  for (std::uint32_t i = 0; i < t.triangle_count; ++i) {
    for (std::uint32_t k = 0; k < 3; ++k)
      out.triangles._buffer[3 * i + k] = t.triangles[i][k];
    out.principal_tangent_scs._buffer[2 * i] = t.principal_tangent_scs[i].x();
    out.principal_tangent_scs._buffer[2 * i + 1] = t.principal_tangent_scs[i].y();
  }
  out.uv_scs._length = 2 * t.vertex_count;
  for (std::uint32_t i = 0; i < t.vertex_count; ++i) {
    out.uv_scs._buffer[2 * i] = t.uv_scs[i].x();
    out.uv_scs._buffer[2 * i + 1] = t.uv_scs[i].y();
  }
  out.auth = {};
}

void to_sample(const proto::snapshot::Snapshot& s, proto::dds::MeshSnapshot& out) {
  reserve_all(out);
  const proto::snapshot::SnapshotHeader& h = s.header;
  out.protocol_version = h.protocol_version;
  out.session_id = h.session_id;
  out.sequence_number = h.sequence;
  out.capture_time_ns = h.capture_time_ns;
  out.publish_time_ns = h.publish_time_ns;
  out.vertex_count = h.vertex_count;
  out.visible_fraction = h.visible_fraction;
  out.residual_m = h.residual_m;
  for (int k = 0; k < 3; ++k) {
    out.position_origin_m[k] = h.position_origin_m[static_cast<std::size_t>(k)];
    out.position_scale_m[k] = h.position_scale_m[static_cast<std::size_t>(k)];
  }
  for (int k = 0; k < 2; ++k) {
    out.uv_origin_m[k] = h.uv_origin_m[static_cast<std::size_t>(k)];
    out.uv_scale_m[k] = h.uv_scale_m[static_cast<std::size_t>(k)];
  }
  const std::size_t bytes = h.vertex_count * sizeof(proto::snapshot::QuantizedVertex);
  std::memcpy(out.vertices._buffer, s.vertices.data(), bytes);
  out.vertices._length = static_cast<std::uint32_t>(bytes);
  out.auth = {};
}

}  // namespace imp::dds
