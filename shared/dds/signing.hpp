// Canonical content of the authenticated messages and their HMAC-SHA256 tags (docs/security.md).
//
// The tag covers a domain-separation label ("imp/<type>/v<version>"), every field of the
// message except the tag itself in declaration order, little-endian, sequences as their used
// length followed by the used elements, and last the counter. Host (signs) and target (verifies)
// both call these, so they cannot disagree.
//
// Task and MeshTopology: counter = a strictly increasing writer counter (auth::next_counter).
// MeshSnapshot: counter = sequence_number, and the session id is covered, so a snapshot is
// bound to the session of the authenticated topology.
// I/O threads only (OpenSSL allocates).
#pragma once

#include "protocol/dds/messages.hpp"
#include "shared/auth/hmac.hpp"

namespace imp::dds {

[[nodiscard]] auth::Tag compute_tag(auth::HmacSha256& mac, const proto::dds::MeshTopology& m);
[[nodiscard]] auth::Tag compute_tag(auth::HmacSha256& mac, const proto::dds::MeshSnapshot& m);
[[nodiscard]] auth::Tag compute_tag(auth::HmacSha256& mac, const proto::dds::Task& m);

/// Sets m.auth.counter (Task/Topology: `counter`; Snapshot: its sequence_number) and the tag.
void sign(auth::HmacSha256& mac, proto::dds::MeshTopology& m, std::uint64_t counter);
void sign(auth::HmacSha256& mac, proto::dds::Task& m, std::uint64_t counter);
void sign(auth::HmacSha256& mac, proto::dds::MeshSnapshot& m);

/// True when the message's tag matches its content and counter (constant-time compare).
[[nodiscard]] bool verify(auth::HmacSha256& mac, const proto::dds::MeshTopology& m);
[[nodiscard]] bool verify(auth::HmacSha256& mac, const proto::dds::MeshSnapshot& m);
[[nodiscard]] bool verify(auth::HmacSha256& mac, const proto::dds::Task& m);

/// True when the tag is all zeros (an unsigned message).
[[nodiscard]] bool is_unsigned(const proto::dds::Auth& a);

}  // namespace imp::dds
