// imp-target's input of source = "dds": a TargetLink (target/dds) wired to the controller. The
// link thread validates every sample, hands accepted ones to the controller's lock-free producer
// API, drains the controller's telemetry (passing each record to `on_telemetry`) and publishes
// ControllerStatus. The control thread never waits on any of it.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "target/app/target_config.hpp"
#include "target/control/controller.hpp"

namespace imp::link {
class TargetLink;
}

namespace imp::app {

/// The repository's loopback-only Cyclone configuration, used when CYCLONEDDS_URI is unset.
[[nodiscard]] std::string default_dds_config_uri();

class DdsInput {
 public:
  /// Creates the DDS entities (throws std::invalid_argument on a bad key file, std::runtime_error
  /// when DDS cannot start).
  DdsInput(control::Controller& controller, const LinkSettings& settings,
           std::function<void(const control::Telemetry&)> on_telemetry);
  ~DdsInput();
  DdsInput(const DdsInput&) = delete;
  DdsInput& operator=(const DdsInput&) = delete;

  void start();
  void stop();

  /// One line: accepted samples, hosts alive, lost events, rejections by reason.
  [[nodiscard]] std::string summary() const;

 private:
  std::unique_ptr<link::TargetLink> link_;
};

}  // namespace imp::app
