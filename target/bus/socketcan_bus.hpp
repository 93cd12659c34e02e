// CanBus over a Linux SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW) on a named interface.
//
// open() is configuration time: it checks the arguments, creates the socket non-blocking,
// installs one receive filter per reply id (CAN_RAW_FILTER: standard data frames with exactly
// those ids, nothing else), enables error frames (CAN_RAW_ERR_FILTER: bus-off, controller,
// protocol, transceiver, no-ACK, TX timeout, restarted; not the flooding bus-error class) and
// binds to the interface. Failures come back as text naming the interface and the cause
// ("AF_CAN not supported by this kernel: …", "CAN interface 'can0' not found …").
//
// send() and receive() are each one non-blocking system call: a full transmit queue (EAGAIN or
// ENOBUFS — the qdisc or driver queue of a CAN interface reports the latter) is kWouldBlock
// and counted; error frames are decoded into the counters and returned as kErrorFrame.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>

#include "target/bus/can_bus.hpp"

namespace imp::bus {

struct SocketCanOptions {
  /// Also report the bus-error class (every bit error on the wire; can flood on a bad bus).
  bool report_bus_errors = false;
};

class SocketCanBus final : public CanBus {
 public:
  /// Opens `interface` (e.g. "can0", "vcan0") receiving only standard data frames whose id is
  /// in `reply_ids` (each ≤ 0x7FF, at most 64; empty: no data frames, error frames only).
  /// Configuration time: allocates, may take milliseconds.
  [[nodiscard]] static OpenResult<SocketCanBus> open(const std::string& interface,
                                                     std::span<const std::uint32_t> reply_ids,
                                                     const SocketCanOptions& options = {});

  /// Whether this kernel offers AF_CAN raw sockets; `why` receives the reason when it does not.
  [[nodiscard]] static bool af_can_supported(std::string* why = nullptr);

  ~SocketCanBus() override;

  /// @note real-time safe
  [[nodiscard]] BusStatus send(const proto::CanFrame& frame) override;
  /// @note real-time safe
  [[nodiscard]] BusStatus receive(proto::CanFrame& frame) override;
  [[nodiscard]] const char* name() const override { return name_.c_str(); }

  /// The socket's file descriptor (to poll() on it outside the control loop).
  [[nodiscard]] int fd() const { return fd_; }

  /// Most reply ids one socket filters on.
  static constexpr std::size_t kMaxFilters = 64;

 private:
  SocketCanBus(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}

  int fd_ = -1;
  std::string name_;
};

}  // namespace imp::bus
