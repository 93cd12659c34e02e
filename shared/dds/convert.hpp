// Copies between the fixed-capacity C++ models and the generated DDS samples (no validation:
// the target validates in target/dds/sample_validation.hpp).
//
// to_sample() reserves each sequence's full capacity the first time (configuration-time
// allocation), then only copies: the host calls it once per frame without allocating.
#pragma once

#include "protocol/dds/messages.hpp"
#include "protocol/snapshot/snapshot_layout.hpp"
#include "shared/geometry/mesh_model.hpp"

namespace imp::dds {

/// Fills a MeshTopology sample (version, capacities, counts, triangles, SCS uv, tangents);
/// auth is left zero. @pre counts within capacities.
void to_sample(const geo::PatchTopology& topology, proto::dds::MeshTopology& out);

/// Fills a MeshSnapshot sample from a wire snapshot (header fields and vertex_count · 14 bytes);
/// auth is left zero. @pre header.vertex_count ≤ kMaxPatchVertices.
void to_sample(const proto::snapshot::Snapshot& snapshot, proto::dds::MeshSnapshot& out);

/// Gives every sequence of the sample its capacity (for readers, so takes do not allocate).
void reserve_all(proto::dds::MeshTopology& sample);
void reserve_all(proto::dds::MeshSnapshot& sample);
void reserve_all(proto::dds::Task& sample);
void reserve_all(proto::dds::CameraFrame& sample);

}  // namespace imp::dds
