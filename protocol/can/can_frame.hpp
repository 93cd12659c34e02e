// One classical CAN frame, laid out byte for byte as Linux `struct can_frame` (<linux/can.h>).
//
// The same 16 bytes travel on every CAN backend: a SocketCAN raw socket reads and writes them
// directly, and the Unix-socket fake bus carries them as one SOCK_SEQPACKET message each. The
// header depends on nothing (protocol/ is dependency-free); target/bus/socketcan_bus.cpp
// static_asserts that this layout and the kernel's agree, and that the flag and error-class
// constants below equal the kernel's.
//
// Layout (offsets in bytes):
//   0  can_id    u32, host byte order: bits 0–28 identifier (11-bit standard or 29-bit
//                extended), bit 29 error frame, bit 30 remote request, bit 31 extended format
//   4  len       payload length 0..8
//   5  pad       zero
//   6  res0      zero
//   7  len8_dlc  raw DLC 9..15 when len == 8 and the driver reports it, else 0
//   8  data[8]   payload, 8-byte aligned
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

namespace imp::proto {

/// Bit 31 of can_id: 29-bit extended frame format.
inline constexpr std::uint32_t kCanEffFlag = 0x80000000U;
/// Bit 30 of can_id: remote transmission request.
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000U;
/// Bit 29 of can_id: error frame (SocketCAN error reporting; never on the wire).
inline constexpr std::uint32_t kCanErrFlag = 0x20000000U;
/// Identifier bits of a standard (11-bit) frame.
inline constexpr std::uint32_t kCanSffMask = 0x000007FFU;
/// Identifier bits of an extended (29-bit) frame.
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFU;
/// Maximum payload of a classical CAN frame [bytes].
inline constexpr std::size_t kCanMaxDataLength = 8;

/// Error classes carried in the identifier bits of an error frame (can_id has kCanErrFlag), as
/// <linux/can/error.h> defines them. Details are in the payload bytes named per class.
namespace can_error {
inline constexpr std::uint32_t kTxTimeout = 0x001U;        ///< TX timeout (by the netdevice driver)
inline constexpr std::uint32_t kLostArbitration = 0x002U;  ///< data[0]: bit number
inline constexpr std::uint32_t kController = 0x004U;       ///< data[1]: kCtrl* bits
inline constexpr std::uint32_t kProtocol = 0x008U;         ///< data[2]: type, data[3]: location
inline constexpr std::uint32_t kTransceiver = 0x010U;      ///< data[4]: transceiver status
inline constexpr std::uint32_t kNoAck = 0x020U;            ///< no ACK received on transmission
inline constexpr std::uint32_t kBusOff = 0x040U;           ///< controller went bus-off
inline constexpr std::uint32_t kBusError = 0x080U;         ///< bus error (may flood)
inline constexpr std::uint32_t kRestarted = 0x100U;        ///< controller restarted
// data[1] of a kController error frame.
inline constexpr std::uint8_t kCtrlRxOverflow = 0x01U;
inline constexpr std::uint8_t kCtrlTxOverflow = 0x02U;
inline constexpr std::uint8_t kCtrlRxWarning = 0x04U;
inline constexpr std::uint8_t kCtrlTxWarning = 0x08U;
inline constexpr std::uint8_t kCtrlRxPassive = 0x10U;
inline constexpr std::uint8_t kCtrlTxPassive = 0x20U;
inline constexpr std::uint8_t kCtrlActive = 0x40U;  ///< recovered to error-active
}  // namespace can_error

/// A classical CAN frame with the exact layout of Linux `struct can_frame`. Trivially copyable:
/// it is sent and received as its 16 bytes.
struct CanFrame {
  std::uint32_t can_id = 0;  ///< identifier and the kCan*Flag bits
  std::uint8_t len = 0;      ///< payload length [bytes], 0..8
  std::uint8_t pad = 0;
  std::uint8_t res0 = 0;
  std::uint8_t len8_dlc = 0;
  alignas(8) std::array<std::uint8_t, kCanMaxDataLength> data{};

  /// The identifier without flag bits (11 or 29 bits).
  [[nodiscard]] constexpr std::uint32_t id() const {
    return (can_id & kCanEffFlag) != 0 ? (can_id & kCanEffMask) : (can_id & kCanSffMask);
  }
  [[nodiscard]] constexpr bool is_extended() const { return (can_id & kCanEffFlag) != 0; }
  [[nodiscard]] constexpr bool is_remote() const { return (can_id & kCanRtrFlag) != 0; }
  [[nodiscard]] constexpr bool is_error() const { return (can_id & kCanErrFlag) != 0; }
  /// A standard-format data frame (no EFF, RTR or ERR flag): the only kind the MIT codec uses.
  [[nodiscard]] constexpr bool is_standard_data() const {
    return (can_id & (kCanEffFlag | kCanRtrFlag | kCanErrFlag)) == 0;
  }
  /// The payload as a span of `len` bytes (at most 8, whatever len says).
  [[nodiscard]] constexpr std::span<const std::uint8_t> payload() const {
    return std::span<const std::uint8_t>(data.data(), len <= kCanMaxDataLength ? len : 8U);
  }

  friend constexpr bool operator==(const CanFrame&, const CanFrame&) = default;
};

/// A standard-format data frame with identifier `id` (11 bits, masked) and the given payload.
/// @pre payload.size() <= 8 (longer payloads are cut to 8 bytes).
[[nodiscard]] constexpr CanFrame make_standard_frame(std::uint32_t id,
                                                     std::span<const std::uint8_t> payload) {
  CanFrame frame;
  frame.can_id = id & kCanSffMask;
  const std::size_t n = payload.size() <= kCanMaxDataLength ? payload.size() : kCanMaxDataLength;
  frame.len = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i)
    frame.data[i] = payload[i];
  return frame;
}

static_assert(sizeof(CanFrame) == 16, "CanFrame must be the 16 bytes of struct can_frame");
static_assert(alignof(CanFrame) == 8, "struct can_frame is 8-byte aligned (its data is)");
static_assert(offsetof(CanFrame, can_id) == 0);
static_assert(offsetof(CanFrame, len) == 4);
static_assert(offsetof(CanFrame, pad) == 5);
static_assert(offsetof(CanFrame, res0) == 6);
static_assert(offsetof(CanFrame, len8_dlc) == 7);
static_assert(offsetof(CanFrame, data) == 8);
static_assert(sizeof(CanFrame::data) == kCanMaxDataLength);
static_assert(std::is_trivially_copyable_v<CanFrame>);
static_assert(std::is_standard_layout_v<CanFrame>);

}  // namespace imp::proto
