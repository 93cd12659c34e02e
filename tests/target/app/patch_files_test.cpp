// The file formats imp-target reads until DDS exists, and the demo balloon.
#include "target/app/patch_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "shared/geometry/patch_index.hpp"
#include "shared/snapshot/snapshot_codec.hpp"
#include "tests/target/bus/temp_dir.hpp"

namespace imp::app {
namespace {

TEST(DemoBalloon, TopologyIsAValidDiscAndStatesLieOnTheBreathingSphere) {
  SphereCapDemo d;
  auto t = std::make_unique<geo::PatchTopology>();
  ASSERT_EQ(make_demo_topology(d, *t), "");
  EXPECT_GT(t->triangle_count, 500u);
  EXPECT_EQ(t->uv_scs[t->seed_vertex].norm(), 0.0);
  auto index = std::make_unique<geo::PatchIndex>();
  ASSERT_EQ(geo::build_patch_index(*t, *index), geo::IndexError::kOk);
  auto s = std::make_unique<geo::PatchState>();
  make_demo_state(d, *t, 1.0, *s);  // quarter period at 0.25 Hz: R = radius + amplitude
  ASSERT_TRUE(geo::validate_state(*t, *s).ok());
  for (std::uint32_t v = 0; v < s->vertex_count; v += 37) {
    EXPECT_NEAR((s->position[v] - d.center_m).norm(), d.radius_m + d.amplitude_m, 1e-12);
    EXPECT_NEAR(s->uv_dcs[v].norm(), t->uv_scs[v].norm() * 1.05, 1e-12);
  }
}

TEST(PatchFiles, TopologyRoundTripsExactly) {
  test::TempDir dir;
  auto t = std::make_unique<geo::PatchTopology>();
  ASSERT_EQ(make_demo_topology({}, *t), "");
  const std::string path = dir.file("t.txt");
  ASSERT_EQ(write_topology_file(path, *t), "");
  auto back = std::make_unique<geo::PatchTopology>();
  ASSERT_EQ(read_topology_file(path, *back), "");
  EXPECT_EQ(back->session_id, t->session_id);
  ASSERT_EQ(back->triangle_count, t->triangle_count);
  for (std::uint32_t v = 0; v < t->vertex_count; ++v)
    EXPECT_EQ(back->uv_scs[v], t->uv_scs[v]);
  for (std::uint32_t k = 0; k < t->triangle_count; ++k)
    EXPECT_EQ(back->triangles[k], t->triangles[k]);
}

TEST(PatchFiles, BadTopologyFilesAreReportedWithFileAndLine) {
  test::TempDir dir;
  auto t = std::make_unique<geo::PatchTopology>();
  const auto write = [&](const std::string& text) {
    std::ofstream(dir.file("b.txt")) << text;
    return read_topology_file(dir.file("b.txt"), *t);
  };
  EXPECT_NE(write("hello\n").find("b.txt:1: expected the header"), std::string::npos);
  EXPECT_NE(write("imp-topology 1\nsession 1\ncounts 3 1 0\nv 0 0\nv 1 0\nv 0 1\nt 0 1 7 1 0\n")
                .find("b.txt:7: vertex index 7 out of range"),
            std::string::npos);
  EXPECT_NE(write("imp-topology 1\nsession 1\ncounts 99999 1 0\n").find("vertex count"),
            std::string::npos);
  // Clockwise in SCS: validate_topology refuses it.
  EXPECT_NE(write("imp-topology 1\nsession 1\ncounts 3 1 0\nv 0 0\nv 0 1\nv 1 0\nt 0 1 2 1 0\n")
                .find("invalid topology"),
            std::string::npos);
  EXPECT_NE(read_topology_file(dir.file("missing.txt"), *t).find("cannot open"), std::string::npos);
}

TEST(PatchFiles, SnapshotSequencesRoundTripAndCorruptionIsReported) {
  test::TempDir dir;
  SphereCapDemo d;
  ASSERT_EQ(write_demo_files(d, dir.file("."), 30.0), "");
  std::vector<WireSnapshot> seq;
  ASSERT_EQ(read_snapshot_sequence(dir.file("snapshots.bin"), seq), "");
  EXPECT_EQ(seq.size(), 120u);  // one 4 s period at 30 Hz
  auto snap = std::make_unique<snapshot::Snapshot>();
  auto state = std::make_unique<geo::PatchState>();
  ASSERT_EQ(snapshot::from_bytes(seq[30], *snap), snapshot::CodecStatus::kOk);
  ASSERT_EQ(snapshot::decode(*snap, *state), snapshot::CodecStatus::kOk);
  EXPECT_EQ(snap->header.session_id, d.session_id);
  // Snapshot 30 is at t = 1 s: R = 10.5 cm, within the codec's 50 µm.
  EXPECT_NEAR((state->position[0] - d.center_m).norm(), 0.105, 5e-5);

  // Truncation and a wrong magic are named.
  std::vector<char> bytes;
  {
    std::ifstream in(dir.file("snapshots.bin"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(dir.file("cut.bin"), std::ios::binary).write(bytes.data(), 8 + 4 + 100);
  EXPECT_NE(read_snapshot_sequence(dir.file("cut.bin"), seq).find("record 0: truncated"),
            std::string::npos);
  bytes[0] = 'X';
  std::ofstream(dir.file("magic.bin"), std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_NE(read_snapshot_sequence(dir.file("magic.bin"), seq).find("magic"), std::string::npos);
}

/// Writes the layout of host/pipeline/snapshot_file.hpp (IMPSNAPF v1) byte by byte.
void write_host_file(const std::string& path, const geo::PatchTopology& t,
                     const std::vector<WireSnapshot>& snaps, bool corrupt_tangent = false) {
  std::ofstream f(path, std::ios::binary);
  const auto put = [&](const void* p, std::size_t n) {
    f.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
  };
  const std::uint32_t version = 1;
  put("IMPSNAPF", 8);
  put(&version, 4);
  const std::uint32_t kind_t = 1;
  const auto size_t_rec = static_cast<std::uint32_t>(20 + t.triangle_count * 6 +
                                                     t.vertex_count * 16 + t.triangle_count * 16);
  put(&kind_t, 4);
  put(&size_t_rec, 4);
  put(&t.session_id, 8);
  put(&t.vertex_count, 4);
  put(&t.triangle_count, 4);
  put(&t.seed_vertex, 4);
  for (std::uint32_t k = 0; k < t.triangle_count; ++k)
    put(t.triangles[k].data(), 6);
  for (std::uint32_t v = 0; v < t.vertex_count; ++v)
    put(t.uv_scs[v].data(), 16);
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    geo::Vec2 tg = t.principal_tangent_scs[k];
    if (corrupt_tangent && k == 3) tg *= 3.0;
    put(tg.data(), 16);
  }
  for (const WireSnapshot& s : snaps) {
    const std::uint32_t kind_s = 2;
    const auto n = static_cast<std::uint32_t>(s.size());
    put(&kind_s, 4);
    put(&n, 4);
    put(s.data(), s.size());
  }
}

TEST(PatchFiles, ReadsTheFileImpHostWrites) {
  test::TempDir dir;
  SphereCapDemo d;
  ASSERT_EQ(write_demo_files(d, dir.file("."), 30.0), "");
  auto t = std::make_unique<geo::PatchTopology>();
  ASSERT_EQ(read_topology_file(dir.file("topology.txt"), *t), "");
  std::vector<WireSnapshot> seq;
  ASSERT_EQ(read_snapshot_sequence(dir.file("snapshots.bin"), seq), "");
  seq.resize(5);
  write_host_file(dir.file("host.bin"), *t, seq);
  auto back = std::make_unique<geo::PatchTopology>();
  std::vector<WireSnapshot> snaps;
  ASSERT_EQ(read_host_snapshot_file(dir.file("host.bin"), *back, snaps), "");
  EXPECT_EQ(snaps.size(), 5u);
  EXPECT_EQ(snaps[2], seq[2]);
  ASSERT_EQ(back->triangle_count, t->triangle_count);
  for (std::uint32_t k = 0; k < t->triangle_count; ++k)
    EXPECT_EQ(back->triangles[k], t->triangles[k]);
  EXPECT_EQ(back->uv_scs[7], t->uv_scs[7]);
  // A Group B tangent that is not a unit vector is refused by topology validation.
  write_host_file(dir.file("bad.bin"), *t, seq, true);
  EXPECT_NE(
      read_host_snapshot_file(dir.file("bad.bin"), *back, snaps).find("record 0: invalid topology"),
      std::string::npos);
  EXPECT_NE(read_host_snapshot_file(dir.file("snapshots.bin"), *back, snaps).find("IMPSNAPF"),
            std::string::npos);
}

}  // namespace
}  // namespace imp::app
