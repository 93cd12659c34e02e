#include "shared/dds/entity.hpp"

#include <chrono>
#include <cstdlib>
#include <thread>

namespace imp::dds {

namespace {

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw DdsError(what, rc);
}

dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) fail(what, e);
  return e;
}

}  // namespace

DdsError::DdsError(const std::string& what, dds_return_t rc)
    : std::runtime_error("dds: " + what + ": " + dds_strretcode(rc)), rc_(rc) {}

std::string use_default_config(const std::string& default_uri) {
  const char* current = std::getenv("CYCLONEDDS_URI");
  if (current != nullptr && *current != '\0') return current;
  setenv("CYCLONEDDS_URI", default_uri.c_str(), 1);
  return default_uri;
}

std::string loopback_config_uri() {
  return std::string("file://") + IMP_SOURCE_DIR_STRING + "/protocol/dds/cyclonedds-loopback.xml";
}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = std::exchange(other.handle_, 0);
  }
  return *this;
}

Entity::~Entity() {
  if (handle_ > 0) dds_delete(handle_);
}

Participant::Participant(dds_domainid_t domain)
    : Entity(check(dds_create_participant(domain, nullptr, nullptr),
                   "cannot create the domain participant (check CYCLONEDDS_URI)")) {}

Topic::Topic(const Participant& participant, const dds_topic_descriptor_t& descriptor,
             const char* name, TopicKind kind, const LinkTiming& timing)
    : Entity([&] {
        Qos qos = make_qos(kind, timing);
        return check(dds_create_topic(participant.handle(), &descriptor, name, qos.get(), nullptr),
                     std::string("cannot create topic ") + name);
      }()),
      kind_(kind),
      timing_(timing),
      descriptor_(&descriptor) {}

namespace detail {

dds_entity_t create_writer(dds_entity_t participant, const Topic& topic) {
  Qos qos = make_qos(topic.kind(), topic.timing());
  return check(
      dds_create_writer(participant, topic.handle(), qos.get(), nullptr),
      std::string("cannot create the ") + std::string(to_string(topic.kind())) + " writer");
}

dds_entity_t create_reader(dds_entity_t participant, const Topic& topic) {
  Qos qos = make_qos(topic.kind(), topic.timing());
  return check(
      dds_create_reader(participant, topic.handle(), qos.get(), nullptr),
      std::string("cannot create the ") + std::string(to_string(topic.kind())) + " reader");
}

std::int32_t matched_readers(dds_entity_t writer) {
  dds_publication_matched_status_t st{};
  const dds_return_t rc = dds_get_publication_matched_status(writer, &st);
  return rc < 0 ? rc : static_cast<std::int32_t>(st.current_count);
}

std::int32_t matched_writers(dds_entity_t reader) {
  dds_subscription_matched_status_t st{};
  const dds_return_t rc = dds_get_subscription_matched_status(reader, &st);
  return rc < 0 ? rc : static_cast<std::int32_t>(st.current_count);
}

bool wait_matched(dds_entity_t entity, bool writer, std::int32_t n, std::int64_t timeout_ns) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_ns);
  for (;;) {
    const std::int32_t m = writer ? matched_readers(entity) : matched_writers(entity);
    if (m >= n) return true;
    if (m < 0 || std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int take_one(dds_entity_t reader, void* sample, dds_sample_info_t* info) {
  void* samples[1] = {sample};
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, info, 1, 1);
    if (n <= 0) return n;
    if (info->valid_data) return 1;
    // an instance-state-only notification (writer gone): consumed, look for the next one
  }
}

ReaderHealth reader_health(dds_entity_t reader) {
  ReaderHealth h;
  dds_liveliness_changed_status_t live{};
  if (dds_get_liveliness_changed_status(reader, &live) == DDS_RETCODE_OK) {
    h.alive_writers = static_cast<std::int32_t>(live.alive_count);
  }
  dds_requested_deadline_missed_status_t deadline{};
  if (dds_get_requested_deadline_missed_status(reader, &deadline) == DDS_RETCODE_OK) {
    h.deadline_missed_total = deadline.total_count;
  }
  dds_sample_lost_status_t lost{};
  if (dds_get_sample_lost_status(reader, &lost) == DDS_RETCODE_OK) {
    h.lost_samples_total = lost.total_count;
  }
  return h;
}

}  // namespace detail

WaitSet::WaitSet(const Participant& participant)
    : Entity(check(dds_create_waitset(participant.handle()), "cannot create a waitset")),
      guard_(check(dds_create_guardcondition(participant.handle()),
                   "cannot create a guard condition")) {
  const dds_return_t rc = dds_waitset_attach(handle(), guard_.handle(), guard_.handle());
  if (rc < 0) fail("cannot attach the guard condition", rc);
}

void WaitSet::attach_reader(dds_entity_t reader, std::uint32_t status_mask) {
  dds_return_t rc = dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS | status_mask);
  if (rc < 0) fail("cannot set a reader's status mask", rc);
  rc = dds_waitset_attach(handle(), reader, reader);
  if (rc < 0) fail("cannot attach a reader to the waitset", rc);
}

int WaitSet::wait(std::int64_t timeout_ns) {
  const dds_return_t n = dds_waitset_wait(handle(), nullptr, 0, timeout_ns);
  bool triggered = false;
  (void)dds_take_guardcondition(guard_.handle(), &triggered);
  return n < 0 ? 0 : static_cast<int>(n);
}

void WaitSet::wake() {
  (void)dds_set_guardcondition(guard_.handle(), true);
}

}  // namespace imp::dds
