#include "target/bus/unix_can_bus.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace imp::bus {
namespace {

template <class T>
OpenResult<T> failure(std::string text) {
  OpenResult<T> r;
  r.error = std::move(text);
  return r;
}

// Fills a sockaddr_un for `path`; false when the path does not fit.
bool make_address(const std::string& path, struct sockaddr_un& addr) {
  addr = {};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(addr.sun_path)) return false;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return true;
}

std::string path_problem(const std::string& path) {
  if (path.empty()) return "fake CAN bus socket path is empty";
  return "fake CAN bus socket path '" + path + "' is " + std::to_string(path.size()) +
         " bytes, at most " + std::to_string(sizeof(sockaddr_un::sun_path) - 1) + " fit";
}

}  // namespace

UnixCanBus::UnixCanBus(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}

UnixCanBus::~UnixCanBus() {
  close();
}

void UnixCanBus::close() {
  if (fd_ >= 0) {
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
    fd_ = -1;
  }
}

UnixCanBus::Pair UnixCanBus::make_socket_pair() {
  Pair pair;
  int fds[2] = {-1, -1};
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds) < 0) {
    pair.error = "socketpair(AF_UNIX, SOCK_SEQPACKET) failed: " + errno_text(errno);
    return pair;
  }
  pair.a.reset(new UnixCanBus(fds[0], "socketpair:a"));
  pair.b.reset(new UnixCanBus(fds[1], "socketpair:b"));
  return pair;
}

OpenResult<UnixCanBus> UnixCanBus::connect(const std::string& path) {
  struct sockaddr_un addr;
  if (!make_address(path, addr)) return failure<UnixCanBus>(path_problem(path));
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return failure<UnixCanBus>("socket(AF_UNIX, SOCK_SEQPACKET) failed: " + errno_text(errno));
  }
  // Connect blocking (configuration time), then switch to non-blocking for the loop.
  if (::connect(fd, reinterpret_cast<const struct sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int err = errno;
    ::close(fd);
    return failure<UnixCanBus>(
        "cannot connect to the fake CAN bus at '" + path + "': " + errno_text(err) +
        (err == ENOENT || err == ECONNREFUSED ? " (is the actuator emulation listening?)" : ""));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
    const int err = errno;
    ::close(fd);
    return failure<UnixCanBus>("cannot make '" + path + "' non-blocking: " + errno_text(err));
  }
  OpenResult<UnixCanBus> r;
  r.bus.reset(new UnixCanBus(fd, "unix:" + path));
  return r;
}

BusStatus UnixCanBus::closed_by_peer() {
  if (!peer_gone_) {
    peer_gone_ = true;
    ++counters_.peer_closed;
  }
  return BusStatus::kClosed;
}

BusStatus UnixCanBus::send(const proto::CanFrame& frame) {
  if (fd_ < 0 || peer_gone_) return BusStatus::kClosed;
  const ssize_t n = ::send(fd_, &frame, sizeof(frame), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof(frame))) {
    ++counters_.sent;
    return BusStatus::kOk;
  }
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
      ++counters_.tx_would_block;
      return BusStatus::kWouldBlock;
    }
    if (err == EPIPE || err == ECONNRESET || err == ENOTCONN) return closed_by_peer();
  }
  ++counters_.tx_errors;
  return BusStatus::kError;
}

BusStatus UnixCanBus::receive(proto::CanFrame& frame) {
  if (fd_ < 0 || peer_gone_) return BusStatus::kClosed;
  proto::CanFrame in;
  // MSG_TRUNC: the return value is the message's real length, so an oversized one is seen.
  const ssize_t n = ::recv(fd_, &in, sizeof(in), MSG_DONTWAIT | MSG_TRUNC);
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK) return BusStatus::kEmpty;
    if (err == ECONNRESET || err == ENOTCONN) return closed_by_peer();
    ++counters_.rx_errors;
    return BusStatus::kError;
  }
  if (n == 0) {
    // End of stream, or an (unexpected) empty message: only the former raises POLLRDHUP/POLLHUP.
    struct pollfd p {
      fd_, POLLRDHUP, 0
    };
    if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP)) != 0) {
      return closed_by_peer();
    }
  }
  if (n != static_cast<ssize_t>(sizeof(in))) {
    ++counters_.rx_errors;
    ++counters_.rx_malformed;
    return BusStatus::kError;
  }
  frame = in;
  if (in.is_error()) {
    account_error_frame(in, counters_);
    return BusStatus::kErrorFrame;
  }
  ++counters_.received;
  return BusStatus::kOk;
}

// ---- listener ------------------------------------------------------------------------------

OpenResult<UnixCanListener> UnixCanListener::listen(const std::string& path) {
  struct sockaddr_un addr;
  if (!make_address(path, addr)) return failure<UnixCanListener>(path_problem(path));

  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      return failure<UnixCanListener>("fake CAN bus path '" + path +
                                      "' exists and is not a socket");
    }
    // A socket file: live if someone accepts on it, stale otherwise.
    const int probe = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (probe >= 0) {
      const bool live =
          ::connect(probe, reinterpret_cast<const struct sockaddr*>(&addr), sizeof(addr)) == 0;
      ::close(probe);
      if (live) {
        return failure<UnixCanListener>("fake CAN bus path '" + path +
                                        "' is in use by another process");
      }
    }
    ::unlink(path.c_str());
  }

  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return failure<UnixCanListener>("socket(AF_UNIX, SOCK_SEQPACKET) failed: " + errno_text(errno));
  }
  if (::bind(fd, reinterpret_cast<const struct sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int err = errno;
    ::close(fd);
    return failure<UnixCanListener>("cannot bind the fake CAN bus to '" + path +
                                    "': " + errno_text(err));
  }
  if (::listen(fd, 1) < 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(path.c_str());
    return failure<UnixCanListener>("cannot listen on '" + path + "': " + errno_text(err));
  }
  OpenResult<UnixCanListener> r;
  r.bus.reset(new UnixCanListener(fd, path));
  return r;
}

UnixCanListener::~UnixCanListener() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
}

OpenResult<UnixCanBus> UnixCanListener::accept(int timeout_ms) {
  struct pollfd p {
    fd_, POLLIN, 0
  };
  int ready = 0;
  do {
    ready = ::poll(&p, 1, timeout_ms);
  } while (ready < 0 && errno == EINTR);
  if (ready < 0) {
    return failure<UnixCanBus>("waiting for a peer on '" + path_ + "': " + errno_text(errno));
  }
  if (ready == 0) {
    return failure<UnixCanBus>("no peer connected to '" + path_ + "' within " +
                               std::to_string(timeout_ms) + " ms");
  }
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) {
    return failure<UnixCanBus>("accept on '" + path_ + "' failed: " + errno_text(errno));
  }
  OpenResult<UnixCanBus> r;
  r.bus.reset(new UnixCanBus(fd, "unix:" + path_));
  return r;
}

}  // namespace imp::bus
