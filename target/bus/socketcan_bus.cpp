#include "target/bus/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstddef>
#include <cstring>

namespace imp::bus {

// proto::CanFrame is struct can_frame, byte for byte.
static_assert(sizeof(proto::CanFrame) == sizeof(struct can_frame));
static_assert(alignof(proto::CanFrame) == alignof(struct can_frame));
static_assert(offsetof(proto::CanFrame, can_id) == offsetof(struct can_frame, can_id));
static_assert(offsetof(proto::CanFrame, len) == offsetof(struct can_frame, len));
static_assert(offsetof(proto::CanFrame, pad) == offsetof(struct can_frame, __pad));
static_assert(offsetof(proto::CanFrame, res0) == offsetof(struct can_frame, __res0));
static_assert(offsetof(proto::CanFrame, len8_dlc) == offsetof(struct can_frame, len8_dlc));
static_assert(offsetof(proto::CanFrame, data) == offsetof(struct can_frame, data));
static_assert(sizeof(proto::CanFrame::data) == sizeof(can_frame::data));
static_assert(proto::kCanEffFlag == CAN_EFF_FLAG && proto::kCanRtrFlag == CAN_RTR_FLAG &&
              proto::kCanErrFlag == CAN_ERR_FLAG);
static_assert(proto::kCanSffMask == CAN_SFF_MASK && proto::kCanEffMask == CAN_EFF_MASK);
static_assert(proto::kCanMaxDataLength == CAN_MAX_DLEN);
static_assert(proto::can_error::kTxTimeout == CAN_ERR_TX_TIMEOUT &&
              proto::can_error::kLostArbitration == CAN_ERR_LOSTARB &&
              proto::can_error::kController == CAN_ERR_CRTL &&
              proto::can_error::kProtocol == CAN_ERR_PROT &&
              proto::can_error::kTransceiver == CAN_ERR_TRX &&
              proto::can_error::kNoAck == CAN_ERR_ACK &&
              proto::can_error::kBusOff == CAN_ERR_BUSOFF &&
              proto::can_error::kBusError == CAN_ERR_BUSERROR &&
              proto::can_error::kRestarted == CAN_ERR_RESTARTED);
static_assert(proto::can_error::kCtrlRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW &&
              proto::can_error::kCtrlTxOverflow == CAN_ERR_CRTL_TX_OVERFLOW &&
              proto::can_error::kCtrlRxWarning == CAN_ERR_CRTL_RX_WARNING &&
              proto::can_error::kCtrlTxWarning == CAN_ERR_CRTL_TX_WARNING &&
              proto::can_error::kCtrlRxPassive == CAN_ERR_CRTL_RX_PASSIVE &&
              proto::can_error::kCtrlTxPassive == CAN_ERR_CRTL_TX_PASSIVE &&
              proto::can_error::kCtrlActive == CAN_ERR_CRTL_ACTIVE);

namespace {

OpenResult<SocketCanBus> failure(std::string text) {
  OpenResult<SocketCanBus> r;
  r.error = std::move(text);
  return r;
}

// Creates the raw socket, or returns -1 with the reason in `why`.
int make_raw_socket(std::string& why) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd >= 0) return fd;
  const int err = errno;
  if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
    why = "AF_CAN not supported by this kernel: " + errno_text(err) +
          " (load the modules: modprobe can can_raw)";
  } else {
    why = "cannot create a CAN_RAW socket: " + errno_text(err);
  }
  return -1;
}

}  // namespace

bool SocketCanBus::af_can_supported(std::string* why) {
  std::string reason;
  const int fd = make_raw_socket(reason);
  if (fd < 0) {
    if (why != nullptr) *why = reason;
    return false;
  }
  ::close(fd);
  return true;
}

OpenResult<SocketCanBus> SocketCanBus::open(const std::string& interface,
                                            std::span<const std::uint32_t> reply_ids,
                                            const SocketCanOptions& options) {
  // Arguments first, so that bad configuration is reported the same on every kernel.
  if (interface.empty()) return failure("CAN interface name is empty");
  if (interface.size() >= IFNAMSIZ) {
    return failure("CAN interface name '" + interface + "' is longer than " +
                   std::to_string(IFNAMSIZ - 1) + " characters");
  }
  if (reply_ids.size() > kMaxFilters) {
    return failure("CAN interface '" + interface + "': " + std::to_string(reply_ids.size()) +
                   " reply ids, at most " + std::to_string(kMaxFilters) + " are supported");
  }
  std::array<struct can_filter, kMaxFilters> filters{};
  for (std::size_t i = 0; i < reply_ids.size(); ++i) {
    if (reply_ids[i] > CAN_SFF_MASK) {
      return failure("CAN interface '" + interface + "': reply id " + std::to_string(reply_ids[i]) +
                     " is not an 11-bit standard id");
    }
    // Exactly this id, standard format, data frame (the EFF and RTR bits must be clear).
    filters[i].can_id = reply_ids[i];
    filters[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }

  std::string why;
  const int fd = make_raw_socket(why);
  if (fd < 0) return failure("CAN interface '" + interface + "': " + why);
  auto fail_closing = [fd, &interface](const std::string& what, int err) {
    ::close(fd);
    return failure("CAN interface '" + interface + "': " + what + ": " + errno_text(err));
  };

  struct ifreq ifr {};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(fd);
    return failure("CAN interface '" + interface + "' not found (" + errno_text(err) +
                   "); on a board: ip link set " + interface +
                   " up type can bitrate 1000000 restart-ms 100");
  }
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    ::close(fd);
    return failure("interface '" + interface + "' is not a CAN interface");
  }
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
    ::close(fd);
    return failure("CAN interface '" + interface + "' is down: ip link set " + interface +
                   " up type can bitrate 1000000 restart-ms 100");
  }

  const socklen_t filter_bytes =
      static_cast<socklen_t>(reply_ids.size() * sizeof(struct can_filter));
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, reply_ids.empty() ? nullptr : filters.data(),
                   filter_bytes) < 0) {
    return fail_closing("setting CAN_RAW_FILTER", errno);
  }
  can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_CRTL | CAN_ERR_PROT |
                            CAN_ERR_TRX | CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  if (options.report_bus_errors) err_mask |= CAN_ERR_BUSERROR;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0) {
    return fail_closing("setting CAN_RAW_ERR_FILTER", errno);
  }

  struct sockaddr_can addr {};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<const struct sockaddr*>(&addr), sizeof(addr)) < 0) {
    return fail_closing("bind", errno);
  }

  OpenResult<SocketCanBus> r;
  r.bus.reset(new SocketCanBus(fd, interface));
  return r;
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

BusStatus SocketCanBus::send(const proto::CanFrame& frame) {
  const ssize_t n = ::send(fd_, &frame, sizeof(frame), MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof(frame))) {
    ++counters_.sent;
    return BusStatus::kOk;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    ++counters_.tx_would_block;
    return BusStatus::kWouldBlock;
  }
  ++counters_.tx_errors;
  return BusStatus::kError;
}

BusStatus SocketCanBus::receive(proto::CanFrame& frame) {
  proto::CanFrame in;
  const ssize_t n = ::recv(fd_, &in, sizeof(in), MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return BusStatus::kEmpty;
    ++counters_.rx_errors;
    return BusStatus::kError;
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

}  // namespace imp::bus
