// libFuzzer target of the target's sample validators (target/dds/sample_validation.hpp).
//
// Each input mutates valid samples (a topology, a snapshot and a task from link_samples.hpp):
//   byte 0        which validators run: 0 topology, 1 snapshot, 2 task, 3 topology then snapshot
//   byte 1        key configured (odd) or not
//   then groups   (what, index, value…) overwriting scalar fields byte-wise, sequence elements
//                 and sequence lengths (bounded by the reserved capacities, like a deserialiser).
// The validators must never crash, read out of bounds, hit UB or accept an inconsistent sample
// (checked: an accepted snapshot's vertex count equals the topology's).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "shared/dds/signing.hpp"
#include "target/dds/sample_validation.hpp"
#include "tests/target/dds/link_samples.hpp"

namespace {

using namespace imp;

struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  std::uint8_t u8() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v = (v << 8) | u8();
    return v;
  }
  void fill(void* dst, std::size_t len) {
    auto* d = static_cast<std::uint8_t*>(dst);
    for (std::size_t i = 0; i < len; ++i)
      d[i] = u8();
  }
};

// Overwrites one scalar byte range [begin, end) of `obj` at a chosen offset, skipping `skip`.
void poke(Bytes& in, void* obj, std::size_t begin, std::size_t end, std::size_t skip = ~0ULL) {
  if (end <= begin) return;
  const std::size_t off = begin + in.u32() % (end - begin);
  if (off == skip) return;
  static_cast<std::uint8_t*>(obj)[off] = in.u8();
}

template <class Seq>
void poke_seq(Bytes& in, Seq& s) {
  using Elem = std::remove_pointer_t<decltype(s._buffer)>;
  if (s._length == 0) return;
  Elem& e = s._buffer[in.u32() % s._length];
  in.fill(&e, sizeof(Elem));
}

template <class Seq>
void set_len(Bytes& in, Seq& s) {
  s._length = in.u32() % (s._maximum + 1);
}

struct State {
  std::unique_ptr<test::LinkSamples> base = test::make_link_samples(77);
  std::unique_ptr<test::LinkSamples> work = test::make_link_samples(77);
  std::unique_ptr<link::SampleValidator> plain;
  std::unique_ptr<link::SampleValidator> keyed;
  auth::Key key;
  State() {
    key.size = 32;
    for (std::size_t i = 0; i < 32; ++i)
      key.bytes[i] = static_cast<std::uint8_t>(i * 7);
    plain = std::make_unique<link::SampleValidator>(link::ValidationConfig{});
    link::ValidationConfig kc;
    kc.key = key;
    keyed = std::make_unique<link::SampleValidator>(kc);
  }
  // Restores `work` from `base` without reallocating (same capacities).
  void reset() {
    auto copy_seq = [](auto& dst, const auto& src) {
      std::memcpy(dst._buffer, src._buffer, sizeof(*src._buffer) * src._length);
      dst._length = src._length;
    };
    auto& t = work->topology.get();
    const auto& bt = base->topology.get();
    std::memcpy(&t, &bt, offsetof(proto::dds::MeshTopology, triangles));
    copy_seq(t.triangles, bt.triangles);
    copy_seq(t.uv_scs, bt.uv_scs);
    copy_seq(t.principal_tangent_scs, bt.principal_tangent_scs);
    t.auth = bt.auth;
    auto& m = work->snap.get();
    const auto& bm = base->snap.get();
    std::memcpy(&m, &bm, offsetof(proto::dds::MeshSnapshot, vertices));
    copy_seq(m.vertices, bm.vertices);
    m.auth = bm.auth;
    auto& k = work->task.get();
    const auto& bk = base->task.get();
    std::memcpy(&k, &bk, offsetof(proto::dds::Task, segments));
    copy_seq(k.segments, bk.segments);
    std::memcpy(&k.offset_start_m, &bk.offset_start_m,
                offsetof(proto::dds::Task, keep_out) - offsetof(proto::dds::Task, offset_start_m));
    k.keep_out._length = 0;
    k.auth = bk.auth;
  }
};

void mutate(Bytes& in, test::LinkSamples& s) {
  auto& t = s.topology.get();
  auto& m = s.snap.get();
  auto& k = s.task.get();
  const int count = in.u8() % 24;
  for (int i = 0; i < count && in.n > 0; ++i) {
    switch (in.u8() % 14) {
      case 0:
        poke(in, &t, 0, offsetof(proto::dds::MeshTopology, triangles));
        break;
      case 1:
        poke_seq(in, t.triangles);
        break;
      case 2:
        poke_seq(in, t.uv_scs);
        break;
      case 3:
        poke_seq(in, t.principal_tangent_scs);
        break;
      case 4:
        if (i % 2 != 0) {
          set_len(in, t.triangles);
        } else {
          set_len(in, t.uv_scs);
        }
        break;
      case 5:
        poke(in, &m, 0, offsetof(proto::dds::MeshSnapshot, vertices));
        break;
      case 6:
        poke_seq(in, m.vertices);
        break;
      case 7:
        set_len(in, m.vertices);
        break;
      case 8:
        poke(in, &k, 0, offsetof(proto::dds::Task, segments), offsetof(proto::dds::Task, loop));
        break;
      case 9:
        poke_seq(in, k.segments);
        break;
      case 10:
        set_len(in, k.segments);
        break;
      case 11:
        poke(in, &k, offsetof(proto::dds::Task, offset_start_m),
             offsetof(proto::dds::Task, keep_out));
        break;
      case 12:
        k.loop = (in.u8() & 1) != 0;
        break;
      case 13:
        set_len(in, t.principal_tangent_scs);
        break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static State st;
  st.reset();
  Bytes in{data, size};
  const std::uint8_t kind = in.u8() % 4;
  const bool keyed = (in.u8() & 1) != 0;
  link::SampleValidator& v = keyed ? *st.keyed : *st.plain;
  mutate(in, *st.work);
  if (keyed && (in.u8() & 1) != 0) {  // sometimes sign after mutating (deep validation paths)
    auth::HmacSha256 mac(st.key);
    dds::sign(mac, st.work->topology.get(), auth::next_counter(0));
    dds::sign(mac, st.work->snap.get());
    dds::sign(mac, st.work->task.get(), auth::next_counter(0));
  }
  if (kind == 0 || kind == 3) (void)v.check_topology(st.work->topology.get());
  if (kind == 1 || kind == 3) {
    if (!v.check_snapshot(st.work->snap.get(), 1'020'000'000).has_value()) {
      if (v.state().vertex_count != v.topology().vertex_count) std::abort();
    }
  }
  if (kind == 2) (void)v.check_task(st.work->task.get());
  return 0;
}
