// The CAN bus as the controller sees it: non-blocking send and receive of 16-byte frames.
//
// Two backends implement it: SocketCanBus (a raw SocketCAN socket on can0, the board) and
// UnixCanBus (an AF_UNIX SOCK_SEQPACKET socket carrying the same frames: the fake bus of the
// tests and the dry run, with the simulator's actuator emulation on the far end).
//
// Opening a bus is configuration time (it may allocate and fails with an error text). After
// that, send() and receive() never block, never allocate, never lock and never throw; each is
// at most one non-blocking system call.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "protocol/can/can_frame.hpp"

namespace imp::bus {

enum class BusStatus : std::uint8_t {
  kOk = 0,      ///< one frame sent / received
  kWouldBlock,  ///< send: the transmit queue is full (EAGAIN, ENOBUFS); the frame was dropped
  kEmpty,       ///< receive: no frame pending
  kErrorFrame,  ///< receive: a CAN error frame arrived; it is accounted in the counters and
                ///< copied out; call receive() again for the next frame
  kError,       ///< the system call failed otherwise, or a frame of the wrong size arrived
  kClosed,      ///< the peer closed the connection (Unix backend) or the socket is not open
};

/// A short name of a status ("ok", "would-block", …) for logs.
[[nodiscard]] const char* to_string(BusStatus status);

/// Event counters of one bus. Read them on the thread that owns the bus.
struct BusCounters {
  std::uint64_t sent = 0;            ///< frames accepted by send()
  std::uint64_t received = 0;        ///< data frames returned by receive() (kOk)
  std::uint64_t tx_would_block = 0;  ///< send() refused: queue full (EAGAIN/EWOULDBLOCK/ENOBUFS)
  std::uint64_t tx_errors = 0;       ///< send() failed for another reason
  std::uint64_t rx_errors = 0;       ///< receive() failed (system call error or malformed frame)
  std::uint64_t rx_malformed = 0;    ///< of rx_errors: a message that was not 16 bytes
  std::uint64_t error_frames = 0;    ///< CAN error frames received (any class)
  std::uint64_t bus_off_events = 0;  ///< error frames with the bus-off class
  std::uint64_t controller_problems = 0;   ///< error frames with the controller class
  std::uint64_t error_passive_events = 0;  ///< controller reached error-passive (RX or TX)
  std::uint64_t rx_overflows = 0;          ///< controller reported an RX buffer overflow
  std::uint64_t protocol_errors = 0;       ///< protocol-violation error frames
  std::uint64_t no_ack_errors = 0;         ///< transmissions nobody acknowledged
  std::uint64_t tx_timeouts = 0;           ///< driver TX timeouts
  std::uint64_t restarts = 0;              ///< controller restarted (after bus-off)
  std::uint64_t peer_closed = 0;           ///< the peer closed the connection (counted once)
};

/// Adds one error frame (can_id has kCanErrFlag) to the counters. Pure, allocation-free.
/// @note real-time safe
void account_error_frame(const proto::CanFrame& frame, BusCounters& counters);

/// A non-blocking frame transport. Not thread-safe: one thread (the control thread) owns it.
class CanBus {
 public:
  CanBus() = default;
  virtual ~CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  /// Queues one frame for transmission; never waits for room.
  /// @note real-time safe (one non-blocking system call)
  [[nodiscard]] virtual BusStatus send(const proto::CanFrame& frame) = 0;

  /// Takes the next pending frame, if any, into `frame`; never waits for one. On kOk and
  /// kErrorFrame `frame` holds the frame; otherwise it is unchanged.
  /// @note real-time safe (one non-blocking system call)
  [[nodiscard]] virtual BusStatus receive(proto::CanFrame& frame) = 0;

  /// A name for logs ("can0", "unix:/tmp/imp-can.sock", "socketpair").
  [[nodiscard]] virtual const char* name() const = 0;

  [[nodiscard]] const BusCounters& counters() const { return counters_; }

 protected:
  BusCounters counters_;
};

/// The result of opening a bus: the bus, or why it could not be opened.
template <class Bus>
struct OpenResult {
  std::unique_ptr<Bus> bus;  ///< null on failure
  std::string error;         ///< empty on success; otherwise names the interface/path and cause
  [[nodiscard]] bool ok() const { return bus != nullptr; }
};

/// strerror(err) as a string, for the backends' error texts (configuration time).
std::string errno_text(int err);

}  // namespace imp::bus
