// CanBus over an AF_UNIX SOCK_SEQPACKET socket: the fake bus. Each message is one 16-byte
// proto::CanFrame, exactly what a SocketCAN socket reads and writes, so the code above the bus
// cannot tell the two apart. Error frames (kCanErrFlag) may be sent through it too, which lets
// an actuator emulation inject bus-off and controller problems; they are counted the same way.
//
// Ways to get one:
//   make_socket_pair()            two connected ends in one process (tests);
//   UnixCanListener::listen(path) + accept()   the end that waits (e.g. the simulator's
//                                 actuator emulation), and
//   UnixCanBus::connect(path)     the end that dials (e.g. the controller), in two processes.
// All of these are configuration time (they allocate, and accept() waits).
//
// send()/receive() use MSG_DONTWAIT (and the socket is O_NONBLOCK besides): a full socket buffer
// is kWouldBlock and counted, never a wait. A closed peer (orderly shutdown, or the process
// died) is kClosed — counted once in peer_closed — and every later call returns kClosed.
// MSG_NOSIGNAL keeps a send to a closed peer from raising SIGPIPE.
#pragma once

#include <string>
#include <utility>

#include "target/bus/can_bus.hpp"

namespace imp::bus {

class UnixCanBus final : public CanBus {
 public:
  struct Pair {
    std::unique_ptr<UnixCanBus> a;  ///< e.g. the controller's end
    std::unique_ptr<UnixCanBus> b;  ///< e.g. the fake actuators' end
    std::string error;              ///< empty on success
    [[nodiscard]] bool ok() const { return a != nullptr && b != nullptr; }
  };

  /// Two connected ends (socketpair). Configuration time.
  [[nodiscard]] static Pair make_socket_pair();

  /// Connects to a UnixCanListener at `path`. Configuration time.
  [[nodiscard]] static OpenResult<UnixCanBus> connect(const std::string& path);

  ~UnixCanBus() override;

  /// @note real-time safe
  [[nodiscard]] BusStatus send(const proto::CanFrame& frame) override;
  /// @note real-time safe
  [[nodiscard]] BusStatus receive(proto::CanFrame& frame) override;
  [[nodiscard]] const char* name() const override { return name_.c_str(); }

  /// The socket's file descriptor (to poll() on it outside the control loop).
  [[nodiscard]] int fd() const { return fd_; }

  /// Shuts the connection down (the peer sees kClosed); later calls here return kClosed.
  void close();

 private:
  friend class UnixCanListener;
  UnixCanBus(int fd, std::string name);
  BusStatus closed_by_peer();

  int fd_ = -1;
  bool peer_gone_ = false;
  std::string name_;
};

/// The listening end of a two-process fake bus: a SOCK_SEQPACKET socket bound to a path.
/// A stale socket file left by a dead process is replaced; a live one is an error.
/// The destructor removes the socket file.
class UnixCanListener {
 public:
  /// Binds and listens on `path` (at most 107 bytes). Configuration time.
  [[nodiscard]] static OpenResult<UnixCanListener> listen(const std::string& path);

  ~UnixCanListener();
  UnixCanListener(const UnixCanListener&) = delete;
  UnixCanListener& operator=(const UnixCanListener&) = delete;

  /// Waits up to `timeout_ms` (< 0: forever) for a peer to connect. Configuration time.
  [[nodiscard]] OpenResult<UnixCanBus> accept(int timeout_ms);

  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  UnixCanListener(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}

  int fd_ = -1;
  std::string path_;
};

}  // namespace imp::bus
