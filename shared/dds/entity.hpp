// Thin RAII over the Cyclone DDS C API (ddsc 0.10), used by host and target.
//
// Each class owns one dds_entity_t and deletes it (and its children) on destruction; they are
// move-only. Construction is configuration time: it allocates and throws DdsError with the
// Cyclone return code's text when something fails (a bad CYCLONEDDS_URI, an unknown topic type).
// write()/take() are what the I/O threads call; they return the Cyclone status and never throw.
//
// The Cyclone configuration comes from CYCLONEDDS_URI. Every imp process sets it to
// protocol/dds/cyclonedds-loopback.xml unless the user gave one (use_default_config()).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include <dds/dds.h>

#include "shared/dds/qos.hpp"

namespace imp::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t rc);
  [[nodiscard]] dds_return_t code() const { return rc_; }

 private:
  dds_return_t rc_;
};

/// Sets CYCLONEDDS_URI to `default_uri` (e.g. "file:///…/cyclonedds-loopback.xml") when the
/// environment does not already name a configuration. Returns the URI in effect.
std::string use_default_config(const std::string& default_uri);

/// The loopback configuration of the source tree this binary was built from (a file:// URI).
[[nodiscard]] std::string loopback_config_uri();

class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept;
  ~Entity();

  [[nodiscard]] dds_entity_t handle() const { return handle_; }
  [[nodiscard]] bool valid() const { return handle_ > 0; }

 private:
  dds_entity_t handle_ = 0;
};

class Participant : public Entity {
 public:
  explicit Participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT);
};

class Topic : public Entity {
 public:
  Topic(const Participant& participant, const dds_topic_descriptor_t& descriptor, const char* name,
        TopicKind kind, const LinkTiming& timing = {});
  [[nodiscard]] TopicKind kind() const { return kind_; }
  [[nodiscard]] const LinkTiming& timing() const { return timing_; }
  [[nodiscard]] const dds_topic_descriptor_t& descriptor() const { return *descriptor_; }

 private:
  TopicKind kind_;
  LinkTiming timing_;
  const dds_topic_descriptor_t* descriptor_;
};

/// Writer of samples of type T (a generated C struct). The QoS is the topic's.
template <class T>
class Writer : public Entity {
 public:
  Writer(const Participant& participant, const Topic& topic) : Entity(create(participant, topic)) {}
  /// Publishes one sample. DDS_RETCODE_OK, or DDS_RETCODE_TIMEOUT when a reliable reader did
  /// not make room within LinkTiming::reliable_max_blocking_ns.
  [[nodiscard]] dds_return_t write(const T& sample) const { return dds_write(handle(), &sample); }
  /// Readers currently matched (discovery done), or a negative Cyclone code.
  [[nodiscard]] std::int32_t matched_readers() const;
  /// Blocks until at least `n` readers are matched or `timeout_ns` passes; true when matched.
  [[nodiscard]] bool wait_for_readers(std::int32_t n, std::int64_t timeout_ns) const;

 private:
  static dds_entity_t create(const Participant& participant, const Topic& topic);
};

/// What a reader knows about the liveliness of its writers and the deadline.
struct ReaderHealth {
  std::int32_t alive_writers = 0;           ///< writers whose liveliness lease is running
  std::uint32_t deadline_missed_total = 0;  ///< requested deadline missed, cumulative
  std::uint32_t lost_samples_total = 0;     ///< samples Cyclone knows it dropped (best effort)
};

/// Reader of samples of type T with one preallocated sample: take() deserialises into it, and
/// Cyclone reuses its sequence buffers when they are large enough, so steady-state takes do not
/// allocate (reserve() sizes them to the capacities once).
template <class T>
class Reader : public Entity {
 public:
  Reader(const Participant& participant, const Topic& topic)
      : Entity(create(participant, topic)), descriptor_(&topic.descriptor()) {}
  Reader(Reader&&) = delete;  // the sample owns Cyclone-allocated buffers
  Reader& operator=(Reader&&) = delete;
  ~Reader();

  /// Takes the oldest unread valid sample into `sample()`. Returns 1 when one was taken, 0 when
  /// none is there, a negative Cyclone code on error. Samples that only carry an instance state
  /// change (no data) are consumed and skipped.
  [[nodiscard]] int take();
  [[nodiscard]] T& sample() { return sample_; }
  [[nodiscard]] const dds_sample_info_t& info() const { return info_; }
  [[nodiscard]] ReaderHealth health() const;
  /// Blocks until at least `n` writers are matched or `timeout_ns` passes.
  [[nodiscard]] bool wait_for_writers(std::int32_t n, std::int64_t timeout_ns) const;

 private:
  static dds_entity_t create(const Participant& participant, const Topic& topic);
  T sample_{};
  dds_sample_info_t info_{};
  const dds_topic_descriptor_t* descriptor_ = nullptr;
};

/// A waitset with a guard condition, so a reader thread can sleep on data and be woken for
/// shutdown.
class WaitSet : public Entity {
 public:
  explicit WaitSet(const Participant& participant);
  /// Wakes the readers' data-available and the status changes in `status_mask`.
  void attach_reader(dds_entity_t reader, std::uint32_t status_mask = 0);
  /// Blocks up to `timeout_ns`; returns the number of triggered conditions (0 on timeout).
  [[nodiscard]] int wait(std::int64_t timeout_ns);
  /// Wakes a wait() from another thread (thread-safe).
  void wake();

 private:
  Entity guard_;
};

// ---- implementation of the templates (non-template parts in entity.cpp) ----
namespace detail {
dds_entity_t create_writer(dds_entity_t participant, const Topic& topic);
dds_entity_t create_reader(dds_entity_t participant, const Topic& topic);
std::int32_t matched_readers(dds_entity_t writer);
std::int32_t matched_writers(dds_entity_t reader);
bool wait_matched(dds_entity_t entity, bool writer, std::int32_t n, std::int64_t timeout_ns);
int take_one(dds_entity_t reader, void* sample, dds_sample_info_t* info);
ReaderHealth reader_health(dds_entity_t reader);
}  // namespace detail

template <class T>
dds_entity_t Writer<T>::create(const Participant& participant, const Topic& topic) {
  return detail::create_writer(participant.handle(), topic);
}
template <class T>
std::int32_t Writer<T>::matched_readers() const {
  return detail::matched_readers(handle());
}
template <class T>
bool Writer<T>::wait_for_readers(std::int32_t n, std::int64_t timeout_ns) const {
  return detail::wait_matched(handle(), true, n, timeout_ns);
}

template <class T>
dds_entity_t Reader<T>::create(const Participant& participant, const Topic& topic) {
  return detail::create_reader(participant.handle(), topic);
}
template <class T>
Reader<T>::~Reader() {
  dds_sample_free(&sample_, descriptor_, DDS_FREE_CONTENTS);
}
template <class T>
int Reader<T>::take() {
  return detail::take_one(handle(), &sample_, &info_);
}
template <class T>
ReaderHealth Reader<T>::health() const {
  return detail::reader_health(handle());
}
template <class T>
bool Reader<T>::wait_for_writers(std::int32_t n, std::int64_t timeout_ns) const {
  return detail::wait_matched(handle(), false, n, timeout_ns);
}

}  // namespace imp::dds
