#include "target/app/dds_input.hpp"

#include <cmath>
#include <stdexcept>

#include "shared/auth/hmac.hpp"
#include "target/dds/controller_hooks.hpp"
#include "target/dds/target_link.hpp"

#ifndef IMP_DEFAULT_DDS_CONFIG
#define IMP_DEFAULT_DDS_CONFIG "protocol/dds/cyclonedds-loopback.xml"
#endif

namespace imp::app {
namespace {

std::int64_t to_ns(double s) {
  return std::llround(s * 1e9);
}

link::LinkConfig link_config(const LinkSettings& s) {
  link::LinkConfig c;
  if (!s.key_file.empty()) {
    std::string error;
    c.validation.key = auth::load_key_file(s.key_file, &error);
    if (!c.validation.key) throw std::invalid_argument("[link] key_file: " + error);
  }
  c.validation.max_pipeline_latency_ns = to_ns(s.max_pipeline_latency_s);
  c.validation.max_clock_offset_ns = to_ns(s.max_clock_offset_s);
  c.timing.snapshot_deadline_ns = to_ns(s.snapshot_deadline_s);
  c.timing.liveliness_lease_ns = to_ns(s.liveliness_lease_s);
  c.status_period_ns = to_ns(s.status_period_s);
  if (s.domain >= 0) c.domain_id = static_cast<std::uint32_t>(s.domain);
  return c;
}

}  // namespace

std::string default_dds_config_uri() {
  return std::string("file://") + IMP_DEFAULT_DDS_CONFIG;
}

DdsInput::DdsInput(control::Controller& controller, const LinkSettings& settings,
                   std::function<void(const control::Telemetry&)> on_telemetry) {
  link::LinkConfig config = link_config(settings);
  try {
    link_ = std::make_unique<link::TargetLink>(
        std::move(config), link::make_controller_hooks(controller, std::move(on_telemetry)));
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("DDS link: ") + e.what());
  }
}

DdsInput::~DdsInput() {
  stop();
}

void DdsInput::start() {
  link_->start();
}

void DdsInput::stop() {
  if (link_) link_->stop();
}

std::string DdsInput::summary() const {
  const link::LinkCounters c = link_->counters();
  std::string s = "link: accepted " + std::to_string(c.accepted_topologies) + " topologies, " +
                  std::to_string(c.accepted_snapshots) + " snapshots, " +
                  std::to_string(c.accepted_tasks) + " tasks; refused " +
                  std::to_string(c.refused) + "; host lost " + std::to_string(c.host_lost_events) +
                  " times (deadline missed " + std::to_string(c.deadline_missed) +
                  "); status published " + std::to_string(c.status_published) + "; rejected " +
                  std::to_string(c.rejected_total());
  if (c.rejected_total() > 0) {
    s += " (";
    bool first = true;
    for (std::size_t r = 0; r < c.rejected.size(); ++r) {
      if (c.rejected[r] == 0) continue;
      if (!first) s += ", ";
      first = false;
      s += std::string(link::to_string(static_cast<link::RejectReason>(r))) + " " +
           std::to_string(c.rejected[r]);
    }
    s += ")";
  }
  return s;
}

}  // namespace imp::app
