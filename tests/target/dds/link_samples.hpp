// Valid DDS samples for the link tests: a topology and snapshots from the grid patch fixture, a
// circle task. Each test then breaks one field.
#pragma once

#include <cstdint>
#include <memory>

#include "protocol/dds/messages.hpp"
#include "shared/dds/sample.hpp"
#include "tests/support/patch_fixtures.hpp"

namespace imp::test {

struct LinkSamples {
  std::unique_ptr<PatchFixture> patch;
  std::unique_ptr<proto::snapshot::Snapshot> snapshot;  // wire snapshot of patch->state
  dds::OwnedSample<proto::dds::MeshTopology> topology{imp_msg_dds__MeshTopology__desc};
  dds::OwnedSample<proto::dds::MeshSnapshot> snap{imp_msg_dds__MeshSnapshot__desc};
  dds::OwnedSample<proto::dds::Task> task{imp_msg_dds__Task__desc};
};

/// A 12×12 grid patch (session `session_id`), its snapshot number `sequence` captured at
/// `capture_ns` (published 10 ms later), and a 2 cm circle task at 2 cm/s.
[[nodiscard]] std::unique_ptr<LinkSamples> make_link_samples(
    std::uint64_t session_id, std::uint64_t sequence = 1, std::int64_t capture_ns = 1'000'000'000);

/// Re-encodes the snapshot sample for a new sequence number and capture time.
void set_snapshot(LinkSamples& s, std::uint64_t sequence, std::int64_t capture_ns);

}  // namespace imp::test
