#include "shared/dds/signing.hpp"

#include <algorithm>
#include <cstring>
#include <string_view>

#include "shared/dds/sample.hpp"

namespace imp::dds {

namespace {

void label(auth::HmacSha256& mac, std::string_view text, std::uint16_t version) {
  mac.update(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                           text.size()));
  mac.update_u16(version);
}

template <class Seq>
void seq_u16(auth::HmacSha256& mac, const Seq& s) {
  const auto v = view(s);
  mac.update_u32(static_cast<std::uint32_t>(v.size()));
  for (std::uint16_t x : v)
    mac.update_u16(x);
}

template <class Seq>
void seq_f64(auth::HmacSha256& mac, const Seq& s) {
  const auto v = view(s);
  mac.update_u32(static_cast<std::uint32_t>(v.size()));
  mac.update_f64s(v);
}

template <class Seq>
void seq_u8(auth::HmacSha256& mac, const Seq& s) {
  const auto v = view(s);
  mac.update_u32(static_cast<std::uint32_t>(v.size()));
  mac.update(std::span<const std::uint8_t>(v.data(), v.size()));
}

void set_tag(proto::dds::Auth& a, const auth::Tag& tag) {
  std::copy(tag.begin(), tag.end(), std::begin(a.tag));
}

bool check_tag(const proto::dds::Auth& a, const auth::Tag& tag) {
  return auth::tags_equal(std::span<const std::uint8_t>(a.tag, sizeof(a.tag)), tag);
}

}  // namespace

auth::Tag compute_tag(auth::HmacSha256& mac, const proto::dds::MeshTopology& m) {
  mac.reset();
  label(mac, "imp/topology/v", m.protocol_version);
  mac.update_u64(m.session_id);
  mac.update_u32(m.vertex_count);
  mac.update_u32(m.triangle_count);
  mac.update_u32(m.seed_vertex);
  mac.update_u32(m.max_vertices);
  mac.update_u32(m.max_triangles);
  seq_u16(mac, m.triangles);
  seq_f64(mac, m.uv_scs);
  seq_f64(mac, m.principal_tangent_scs);
  mac.update_u64(m.auth.counter);
  return mac.finish();
}

auth::Tag compute_tag(auth::HmacSha256& mac, const proto::dds::MeshSnapshot& m) {
  mac.reset();
  label(mac, "imp/snapshot/v", m.protocol_version);
  mac.update_u64(m.session_id);
  mac.update_u64(m.sequence_number);
  mac.update_i64(m.capture_time_ns);
  mac.update_i64(m.publish_time_ns);
  mac.update_u32(m.vertex_count);
  mac.update_f32(m.visible_fraction);
  mac.update_f32(m.residual_m);
  mac.update_f64s(m.position_origin_m);
  mac.update_f64s(m.position_scale_m);
  mac.update_f64s(m.uv_origin_m);
  mac.update_f64s(m.uv_scale_m);
  seq_u8(mac, m.vertices);
  mac.update_u64(m.auth.counter);
  return mac.finish();
}

auth::Tag compute_tag(auth::HmacSha256& mac, const proto::dds::Task& m) {
  mac.reset();
  label(mac, "imp/task/v", m.protocol_version);
  mac.update_u64(m.task_id);
  mac.update_u8(m.space);
  mac.update_u8(m.tangent_group);
  mac.update_u8(m.loop ? 1 : 0);
  const auto segs = view(m.segments);
  mac.update_u32(static_cast<std::uint32_t>(segs.size()));
  for (const proto::dds::PathSegment& s : segs) {
    mac.update_u8(s.kind);
    mac.update_f64s(s.a);
    mac.update_f64s(s.b);
    mac.update_f64(s.radius_m);
    mac.update_f64(s.angle0_rad);
    mac.update_f64(s.sweep_rad);
    mac.update_f64(s.duration_s);
    mac.update_f64(s.offset0_m);
    mac.update_f64(s.offset1_m);
  }
  mac.update_f64(m.offset_start_m);
  mac.update_f64(m.offset_rate_m_per_s);
  mac.update_f64(m.offset_delay_s);
  mac.update_f64(m.offset_min_m);
  mac.update_f64(m.offset_max_m);
  mac.update_f64(m.spin_rad);
  mac.update_f64s(m.k_translation_n_per_m);
  mac.update_f64s(m.k_rotation_nm_per_rad);
  mac.update_f64s(m.d_translation_n_s_per_m);
  mac.update_f64s(m.d_rotation_nm_s_per_rad);
  mac.update_f64(m.max_contact_force_n);
  mac.update_f64(m.max_speed_m_per_s);
  const auto polys = view(m.keep_out);
  mac.update_u32(static_cast<std::uint32_t>(polys.size()));
  for (const proto::dds::KeepOutPolygon& p : polys)
    seq_f64(mac, p.xy);
  mac.update_u64(m.auth.counter);
  return mac.finish();
}

void sign(auth::HmacSha256& mac, proto::dds::MeshTopology& m, std::uint64_t counter) {
  m.auth.counter = counter;
  set_tag(m.auth, compute_tag(mac, m));
}
void sign(auth::HmacSha256& mac, proto::dds::Task& m, std::uint64_t counter) {
  m.auth.counter = counter;
  set_tag(m.auth, compute_tag(mac, m));
}
void sign(auth::HmacSha256& mac, proto::dds::MeshSnapshot& m) {
  m.auth.counter = m.sequence_number;
  set_tag(m.auth, compute_tag(mac, m));
}

bool verify(auth::HmacSha256& mac, const proto::dds::MeshTopology& m) {
  return check_tag(m.auth, compute_tag(mac, m));
}
bool verify(auth::HmacSha256& mac, const proto::dds::MeshSnapshot& m) {
  return m.auth.counter == m.sequence_number && check_tag(m.auth, compute_tag(mac, m));
}
bool verify(auth::HmacSha256& mac, const proto::dds::Task& m) {
  return check_tag(m.auth, compute_tag(mac, m));
}

bool is_unsigned(const proto::dds::Auth& a) {
  return std::all_of(std::begin(a.tag), std::end(a.tag), [](std::uint8_t b) { return b == 0; });
}

}  // namespace imp::dds
