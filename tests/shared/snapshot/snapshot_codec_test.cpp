// The compact snapshot codec: size per vertex, quantisation error over random inputs at the
// stated limits, wire round trip, and the rejection of bad headers, sizes and values.
#include "shared/snapshot/snapshot_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

namespace imp::snapshot {
namespace {

using geo::Vec2;
using geo::Vec3;
using proto::snapshot::kMaxPositionExtentM;
using proto::snapshot::wire_size;

constexpr double kDeg = std::numbers::pi / 180.0;

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Vec3 v;
  do {
    v = Vec3(g(rng), g(rng), g(rng));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

/// A random state: positions in a box of `extent_m` per axis (corners included, so the
/// bounding box is exactly that), random unit normals, uv in a ±`uv_half_m` square.
std::unique_ptr<geo::PatchState> random_state(std::uint32_t n, double extent_m, double uv_half_m,
                                              std::mt19937_64& rng) {
  auto s = std::make_unique<geo::PatchState>();
  s->vertex_count = n;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3 origin(-1.3, 0.2, 0.7);
  for (std::uint32_t v = 0; v < n; ++v) {
    s->position[v] = origin + extent_m * Vec3(u(rng), u(rng), u(rng));
    s->normal[v] = random_unit(rng);
    s->uv_dcs[v] = uv_half_m * Vec2(2.0 * u(rng) - 1.0, 2.0 * u(rng) - 1.0);
  }
  s->position[0] = origin;
  s->position[1] = origin + Vec3::Constant(extent_m);
  return s;
}

struct Errors {
  double position_m = 0.0;
  double normal_rad = 0.0;
  double uv_m = 0.0;
};

Errors round_trip(const geo::PatchState& in, geo::PatchState& out) {
  auto snap = std::make_unique<Snapshot>();
  EXPECT_EQ(encode(in, {}, *snap), CodecStatus::kOk);
  EXPECT_EQ(decode(*snap, out), CodecStatus::kOk);
  Errors e;
  for (std::uint32_t v = 0; v < in.vertex_count; ++v) {
    e.position_m = std::max(e.position_m, (out.position[v] - in.position[v]).norm());
    const double c = std::clamp(out.normal[v].dot(in.normal[v]), -1.0, 1.0);
    e.normal_rad = std::max(e.normal_rad, std::acos(c));
    e.uv_m = std::max(e.uv_m, (out.uv_dcs[v] - in.uv_dcs[v]).norm());
  }
  return e;
}

TEST(SnapshotLayout, TakesAtMostSixteenBytesPerVertex) {
  EXPECT_LE(sizeof(QuantizedVertex), 16U);
  EXPECT_EQ(wire_size(1000) - wire_size(0), 1000 * sizeof(QuantizedVertex));
  EXPECT_EQ(wire_size(proto::kMaxPatchVertices), sizeof(Snapshot));
}

TEST(SnapshotCodec, QuantisationErrorStaysWithinTheBoundsOverRandomInputs) {
  std::mt19937_64 rng(7);
  auto out = std::make_unique<geo::PatchState>();
  Errors worst;
  // A patch-sized box, a room-sized box and the largest box accepted.
  for (const double extent : {0.08, 1.0, kMaxPositionExtentM}) {
    for (int trial = 0; trial < 5; ++trial) {
      const auto in = random_state(4000, extent, 0.05, rng);
      const Errors e = round_trip(*in, *out);
      EXPECT_LE(e.position_m, std::sqrt(3.0) / 2.0 * extent / 65535.0 * (1.0 + 1e-9));
      worst.position_m = std::max(worst.position_m, e.position_m);
      worst.normal_rad = std::max(worst.normal_rad, e.normal_rad);
      worst.uv_m = std::max(worst.uv_m, e.uv_m);
    }
  }
  std::printf("worst errors: position %.2f um, normal %.5f deg, uv %.3f um\n",
              worst.position_m * 1e6, worst.normal_rad / kDeg, worst.uv_m * 1e6);
  EXPECT_LE(worst.position_m, 0.05e-3);
  EXPECT_LE(worst.normal_rad, 0.05 * kDeg);
  EXPECT_LE(worst.normal_rad, 0.005 * kDeg);  // the header's tighter claim
  EXPECT_LE(worst.uv_m, std::sqrt(2.0) / 2.0 * 0.1 / 65535.0 * (1.0 + 1e-9));
  EXPECT_GT(worst.position_m, 0.0);  // the test measures something
}

TEST(SnapshotCodec, NormalsAtTheOctahedronsSeamsAndPolesStayWithinTheBound) {
  double worst = 0.0;
  std::vector<Vec3> special;
  for (int a = -1; a <= 1; ++a) {
    for (int b = -1; b <= 1; ++b) {
      for (int c = -1; c <= 1; ++c) {
        if (a != 0 || b != 0 || c != 0) special.emplace_back(a, b, c);
      }
    }
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20000; ++k) {  // on the z = 0 seam and the x = 0, y = 0 planes
    special.emplace_back(u(rng), u(rng), 1e-12 * u(rng));
    special.emplace_back(0.0, u(rng), u(rng));
    special.emplace_back(u(rng), 0.0, u(rng));
  }
  for (const Vec3& v : special) {
    if (v.norm() == 0.0) continue;
    const Vec3 n = v.normalized();
    const Vec3 d = decode_octahedral(encode_octahedral(n));
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    worst = std::max(worst, std::acos(std::clamp(d.dot(n), -1.0, 1.0)));
  }
  EXPECT_LE(worst, 0.005 * kDeg);
}

TEST(SnapshotCodec, CarriesTheHeaderFieldsAndSurvivesTheWire) {
  std::mt19937_64 rng(11);
  const auto in = random_state(500, 0.1, 0.04, rng);
  SnapshotInfo info;
  info.session_id = 0x1234567890ULL;
  info.sequence = 77;
  info.capture_time_ns = 123'456'789;
  info.publish_time_ns = 123'999'999;
  info.visible_fraction = 0.625;
  info.residual_m = 0.0004;
  auto snap = std::make_unique<Snapshot>();
  ASSERT_EQ(encode(*in, info, *snap), CodecStatus::kOk);
  std::vector<std::byte> bytes(wire_size(500));
  ASSERT_EQ(to_bytes(*snap, bytes), wire_size(500));
  std::vector<std::byte> too_small(wire_size(500) - 1);
  EXPECT_EQ(to_bytes(*snap, too_small), 0U);
  auto back = std::make_unique<Snapshot>();
  ASSERT_EQ(from_bytes(bytes, *back), CodecStatus::kOk);
  EXPECT_EQ(std::memcmp(back.get(), snap.get(), wire_size(500)), 0);
  const auto& h = back->header;
  EXPECT_EQ(h.session_id, info.session_id);
  EXPECT_EQ(h.sequence, 77U);
  EXPECT_EQ(h.capture_time_ns, 123'456'789);
  EXPECT_EQ(h.publish_time_ns, 123'999'999);
  EXPECT_EQ(h.vertex_count, 500U);
  EXPECT_FLOAT_EQ(h.visible_fraction, 0.625F);
  EXPECT_FLOAT_EQ(h.residual_m, 0.0004F);
  EXPECT_EQ(from_bytes(std::span<const std::byte>(bytes).first(wire_size(500) - 1), *back),
            CodecStatus::kBufferTooSmall);
  EXPECT_EQ(from_bytes(std::span<const std::byte>(bytes).first(10), *back),
            CodecStatus::kBufferTooSmall);
}

TEST(SnapshotCodec, EncodeRejectsWhatItCannotRepresent) {
  std::mt19937_64 rng(5);
  auto in = random_state(100, 0.1, 0.04, rng);
  auto snap = std::make_unique<Snapshot>();
  snap->header.sequence = 999;
  const auto expect = [&](CodecStatus want, const SnapshotInfo& info = {}) {
    EXPECT_EQ(encode(*in, info, *snap), want);
    EXPECT_EQ(snap->header.sequence, 999U) << "out must be untouched on failure";
  };
  in->position[7].x() = std::numeric_limits<double>::quiet_NaN();
  expect(CodecStatus::kNonFinite);
  in->position[7].x() = 0.0;
  in->normal[3] = Vec3::Zero();
  expect(CodecStatus::kZeroNormal);
  in->normal[3] = Vec3::UnitZ();
  in->uv_dcs[4].y() = std::numeric_limits<double>::infinity();
  expect(CodecStatus::kNonFinite);
  in->uv_dcs[4].y() = 0.0;
  in->position[9].z() += kMaxPositionExtentM + 0.01;
  expect(CodecStatus::kPositionRangeTooLarge);
  in->position[9].z() -= kMaxPositionExtentM + 0.01;
  in->uv_dcs[9].x() = 5.0;
  expect(CodecStatus::kUvRangeTooLarge);
  in->uv_dcs[9].x() = 0.0;
  SnapshotInfo bad;
  bad.visible_fraction = 1.5;
  expect(CodecStatus::kBadQuality, bad);
  bad.visible_fraction = 0.5;
  bad.residual_m = -1e-3;
  expect(CodecStatus::kBadQuality, bad);
  bad.residual_m = std::numeric_limits<double>::quiet_NaN();
  expect(CodecStatus::kNonFinite, bad);
  in->vertex_count = 0;
  expect(CodecStatus::kVertexCountOutOfRange);
  in->vertex_count = static_cast<std::uint32_t>(proto::kMaxPatchVertices + 1);
  expect(CodecStatus::kVertexCountOutOfRange);
}

TEST(SnapshotCodec, DecodeRejectsBadHeadersAndCountsEachReason) {
  std::mt19937_64 rng(9);
  const auto in = random_state(50, 0.1, 0.04, rng);
  auto good = std::make_unique<Snapshot>();
  ASSERT_EQ(encode(*in, {}, *good), CodecStatus::kOk);
  auto out = std::make_unique<geo::PatchState>();
  out->vertex_count = 12345;

  struct Case {
    const char* what;
    void (*corrupt)(SnapshotHeader&);
    CodecStatus want;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  static double s_nan = nan;
  const Case cases[] = {
      {"magic", [](SnapshotHeader& h) { h.magic ^= 1U; }, CodecStatus::kBadMagic},
      {"version", [](SnapshotHeader& h) { h.protocol_version++; }, CodecStatus::kVersionMismatch},
      {"zero count", [](SnapshotHeader& h) { h.vertex_count = 0; },
       CodecStatus::kVertexCountOutOfRange},
      {"count above capacity",
       [](SnapshotHeader& h) { h.vertex_count = proto::kMaxPatchVertices + 1; },
       CodecStatus::kVertexCountOutOfRange},
      {"NaN origin", [](SnapshotHeader& h) { h.position_origin_m[1] = s_nan; },
       CodecStatus::kNonFinite},
      {"Inf uv origin",
       [](SnapshotHeader& h) { h.uv_origin_m[0] = std::numeric_limits<double>::infinity(); },
       CodecStatus::kNonFinite},
      {"NaN visible fraction",
       [](SnapshotHeader& h) { h.visible_fraction = std::numeric_limits<float>::quiet_NaN(); },
       CodecStatus::kNonFinite},
      {"NaN scale", [](SnapshotHeader& h) { h.position_scale_m[2] = s_nan; },
       CodecStatus::kPositionRangeTooLarge},
      {"zero scale", [](SnapshotHeader& h) { h.position_scale_m[0] = 0.0; },
       CodecStatus::kPositionRangeTooLarge},
      {"negative scale", [](SnapshotHeader& h) { h.position_scale_m[0] = -1e-6; },
       CodecStatus::kPositionRangeTooLarge},
      {"huge scale", [](SnapshotHeader& h) { h.position_scale_m[0] = 1e-3; },
       CodecStatus::kPositionRangeTooLarge},
      {"huge uv scale", [](SnapshotHeader& h) { h.uv_scale_m[1] = 1.0; },
       CodecStatus::kUvRangeTooLarge},
      {"visible fraction > 1", [](SnapshotHeader& h) { h.visible_fraction = 1.01F; },
       CodecStatus::kBadQuality},
      {"negative residual", [](SnapshotHeader& h) { h.residual_m = -0.1F; },
       CodecStatus::kBadQuality},
  };
  // Counted reasons, as a receiver keeps them (one counter per status).
  std::array<int, 16> rejected{};
  for (const Case& c : cases) {
    auto bad = std::make_unique<Snapshot>(*good);
    c.corrupt(bad->header);
    const CodecStatus got = decode(*bad, *out);
    EXPECT_EQ(got, c.want) << c.what << ": " << to_string(got);
    EXPECT_EQ(check_header(bad->header), c.want) << c.what;
    EXPECT_EQ(out->vertex_count, 12345U) << c.what << ": state must be untouched";
    std::vector<std::byte> bytes(sizeof(Snapshot));
    std::memcpy(bytes.data(), bad.get(), sizeof(Snapshot));
    auto restored = std::make_unique<Snapshot>();
    EXPECT_EQ(from_bytes(bytes, *restored), c.want) << c.what;
    ++rejected[static_cast<std::size_t>(got)];
    EXPECT_NE(to_string(got), "unknown codec status");
  }
  EXPECT_EQ(rejected[static_cast<std::size_t>(CodecStatus::kOk)], 0);
  EXPECT_EQ(rejected[static_cast<std::size_t>(CodecStatus::kPositionRangeTooLarge)], 4);
  EXPECT_EQ(decode(*good, *out), CodecStatus::kOk);
  EXPECT_EQ(out->vertex_count, 50U);
}

TEST(SnapshotCodec, DecodesEveryBitPatternOfTheVerticesToFiniteUnitNormals) {
  // Whatever the vertex bytes, a valid header decodes to finite values and unit normals.
  std::mt19937_64 rng(13);
  const auto in = random_state(300, 0.1, 0.04, rng);
  auto snap = std::make_unique<Snapshot>();
  ASSERT_EQ(encode(*in, {}, *snap), CodecStatus::kOk);
  std::uniform_int_distribution<int> byte(0, 65535);
  for (std::uint32_t v = 0; v < 300; ++v) {
    for (auto& c : snap->vertices[v].normal) c = static_cast<std::uint16_t>(byte(rng));
    for (auto& c : snap->vertices[v].position) c = static_cast<std::uint16_t>(byte(rng));
  }
  snap->vertices[0].normal = {0, 0};
  snap->vertices[1].normal = {65535, 65535};
  snap->vertices[2].normal = {32767, 32768};
  auto out = std::make_unique<geo::PatchState>();
  ASSERT_EQ(decode(*snap, *out), CodecStatus::kOk);
  for (std::uint32_t v = 0; v < 300; ++v) {
    EXPECT_TRUE(out->position[v].allFinite());
    EXPECT_NEAR(out->normal[v].norm(), 1.0, 1e-12) << v;
  }
}

}  // namespace
}  // namespace imp::snapshot
