// The snapshot file of `imp host --out`: round trip, and bad files named with the reason.
#include "host/pipeline/snapshot_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::host {
namespace {

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("imp_snapfile_") + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::unique_ptr<geo::PatchTopology> triangle_topology() {
  auto t = std::make_unique<geo::PatchTopology>();
  t->session_id = 9;
  t->vertex_count = 3;
  t->triangle_count = 1;
  t->triangles[0] = {0, 1, 2};
  t->uv_scs[0] = {0.0, 0.0};
  t->uv_scs[1] = {0.01, 0.0};
  t->uv_scs[2] = {0.0, 0.01};
  t->principal_tangent_scs[0] = {1.0, 0.0};
  return t;
}

std::unique_ptr<proto::snapshot::Snapshot> triangle_snapshot(std::uint64_t sequence) {
  geo::PatchState s;  // Eigen leaves its vectors uninitialised: set every entry that is used
  s.vertex_count = 3;
  s.position[0] = geo::Vec3::Zero();
  s.uv_dcs[0] = geo::Vec2::Zero();
  s.position[1] = {0.01, 0.0, 0.0};
  s.position[2] = {0.0, 0.01, 0.0};
  for (auto& n : s.normal) n = {0.0, 0.0, 1.0};
  s.uv_dcs[1] = {0.01, 0.0};
  s.uv_dcs[2] = {0.0, 0.01};
  auto out = std::make_unique<proto::snapshot::Snapshot>();
  snapshot::SnapshotInfo info;
  info.session_id = 9;
  info.sequence = sequence;
  EXPECT_EQ(snapshot::encode(s, info, *out), snapshot::CodecStatus::kOk);
  return out;
}

TEST(SnapshotFile, RoundTripsTheTopologyAndEverySnapshot) {
  const std::string path = temp_path("ok.bin");
  {
    SnapshotFileWriter w(path);
    w.write_topology(*triangle_topology());
    for (std::uint64_t k = 0; k < 5; ++k) w.write_snapshot(*triangle_snapshot(k));
    w.close();
    EXPECT_EQ(w.snapshots(), 5U);
    EXPECT_EQ(w.bytes(), std::filesystem::file_size(path));
  }
  const SnapshotFile f = read_snapshot_file(path);
  ASSERT_EQ(f.topologies.size(), 1U);
  EXPECT_EQ(f.topologies[0]->session_id, 9U);
  EXPECT_EQ(f.topologies[0]->uv_scs[2], geo::Vec2(0.0, 0.01));
  ASSERT_EQ(f.snapshots.size(), 5U);
  for (std::uint64_t k = 0; k < 5; ++k) {
    EXPECT_EQ(f.snapshots[k]->header.sequence, k);
    EXPECT_EQ(std::memcmp(f.snapshots[k].get(), triangle_snapshot(k).get(),
                          proto::snapshot::wire_size(3)),
              0);
  }
  std::filesystem::remove(path);
}

TEST(SnapshotFile, NamesTheFileAndTheBadRecord) {
  const std::string path = temp_path("bad.bin");
  const auto message = [&] {
    try {
      (void)read_snapshot_file(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  { std::ofstream(path) << "not a snapshot file"; }
  EXPECT_NE(message().find("bad magic"), std::string::npos) << message();
  {
    SnapshotFileWriter w(path);
    w.write_snapshot(*triangle_snapshot(0));
    w.write_snapshot(*triangle_snapshot(1));
    w.close();
  }
  // Truncate the last record; then corrupt the magic of the second snapshot.
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 3);
  EXPECT_NE(message().find("record 1: truncated"), std::string::npos) << message();
  std::filesystem::resize_file(path, 12);
  {
    SnapshotFileWriter w(path);
    w.write_snapshot(*triangle_snapshot(0));
    auto bad = triangle_snapshot(1);
    bad->header.magic = 0;
    w.write_snapshot(*bad);
    w.close();
  }
  EXPECT_NE(message().find("record 1: not a snapshot"), std::string::npos) << message();
  EXPECT_NE(message().find(path), std::string::npos);
  std::filesystem::remove(path);
  EXPECT_NE(message().find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace imp::host
