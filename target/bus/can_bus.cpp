#include "target/bus/can_bus.hpp"

#include <cstring>

namespace imp::bus {

std::string errno_text(int err) { return std::strerror(err); }

const char* to_string(BusStatus status) {
  switch (status) {
    case BusStatus::kOk:
      return "ok";
    case BusStatus::kWouldBlock:
      return "would-block";
    case BusStatus::kEmpty:
      return "empty";
    case BusStatus::kErrorFrame:
      return "error-frame";
    case BusStatus::kError:
      return "error";
    case BusStatus::kClosed:
      return "closed";
  }
  return "unknown";
}

void account_error_frame(const proto::CanFrame& frame, BusCounters& counters) {
  namespace e = proto::can_error;
  const std::uint32_t cls = frame.can_id & proto::kCanEffMask;
  ++counters.error_frames;
  if ((cls & e::kBusOff) != 0) ++counters.bus_off_events;
  if ((cls & e::kController) != 0) {
    ++counters.controller_problems;
    const std::uint8_t status = frame.len >= 2 ? frame.data[1] : 0;
    if ((status & (e::kCtrlRxPassive | e::kCtrlTxPassive)) != 0) ++counters.error_passive_events;
    if ((status & e::kCtrlRxOverflow) != 0) ++counters.rx_overflows;
  }
  if ((cls & e::kProtocol) != 0) ++counters.protocol_errors;
  if ((cls & e::kNoAck) != 0) ++counters.no_ack_errors;
  if ((cls & e::kTxTimeout) != 0) ++counters.tx_timeouts;
  if ((cls & e::kRestarted) != 0) ++counters.restarts;
}

}  // namespace imp::bus
