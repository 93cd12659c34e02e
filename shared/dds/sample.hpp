// Ownership of generated DDS samples and their sequence buffers.
//
// A generated C sample holds dds_sequence_* members whose buffers Cyclone allocates with
// dds_alloc and frees with dds_sample_free. OwnedSample<T> frees them on destruction, and
// reserve() gives a sequence its full capacity once at configuration time, so that filling a
// sample (host) or deserialising into it (target reader) does not allocate afterwards.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <dds/dds.h>

namespace imp::dds {

template <class T>
class OwnedSample {
 public:
  explicit OwnedSample(const dds_topic_descriptor_t& descriptor) : descriptor_(&descriptor) {}
  OwnedSample(const OwnedSample&) = delete;
  OwnedSample& operator=(const OwnedSample&) = delete;
  ~OwnedSample() { dds_sample_free(&sample_, descriptor_, DDS_FREE_CONTENTS); }
  [[nodiscard]] T& get() { return sample_; }
  [[nodiscard]] const T& get() const { return sample_; }
  T* operator->() { return &sample_; }
  const T* operator->() const { return &sample_; }

 private:
  T sample_{};
  const dds_topic_descriptor_t* descriptor_;
};

/// Gives a generated sequence (any dds_sequence_* struct) room for `capacity` elements, keeping
/// its length. Configuration time (allocates with dds_alloc, which aborts on exhaustion).
template <class Seq>
void reserve(Seq& seq, std::uint32_t capacity) {
  using Elem = std::remove_pointer_t<decltype(seq._buffer)>;
  if (seq._maximum >= capacity && seq._buffer != nullptr) return;
  auto* buffer = static_cast<Elem*>(dds_alloc(sizeof(Elem) * capacity));
  if (seq._buffer != nullptr && seq._length > 0) {
    for (std::uint32_t i = 0; i < seq._length && i < capacity; ++i)
      buffer[i] = seq._buffer[i];
  }
  if (seq._release && seq._buffer != nullptr) dds_free(seq._buffer);
  seq._buffer = buffer;
  seq._maximum = capacity;
  seq._release = true;
}

/// The used part of a sequence as a span (empty when the buffer is null).
template <class Seq>
[[nodiscard]] auto view(const Seq& seq) {
  using Elem = std::remove_pointer_t<decltype(seq._buffer)>;
  return std::span<const Elem>(seq._buffer, seq._buffer == nullptr ? 0 : seq._length);
}

}  // namespace imp::dds
