// The "MIT mini-cheetah" impedance frame: the CAN protocol of the mini-cheetah actuator firmware,
// also spoken by many commercial actuators in their "MIT mode".
//
// Command, host → actuator, CAN id = the motor id, 8 bytes, big-endian bit fields:
//
//   byte   0      1      2       3              4       5       6              7
//          p[15:8] p[7:0] v[11:4] v[3:0]|kp[11:8] kp[7:0] kd[11:4] kd[3:0]|t[11:8] t[7:0]
//
//   p  16 bit  position set point      [rad]      p_min..p_max
//   v  12 bit  velocity set point      [rad/s]    v_min..v_max
//   kp 12 bit  position gain           [Nm/rad]   kp_min..kp_max
//   kd 12 bit  velocity (damping) gain [Nm·s/rad] kd_min..kd_max
//   t  12 bit  torque feed-forward     [Nm]       t_min..t_max
//
// The actuator applies τ = kp·(p − q) + kd·(v − q̇) + t. kp = kd = 0 is pure torque control;
// kp = 0, t = 0, v = 0, kd > 0 is a local damper (the controller's safe behaviour in FAULT).
//
// Reply, actuator → host, 6 bytes:
//
//   byte   0   1       2       3       4              5
//          id  p[15:8] p[7:0]  v[11:4] v[3:0]|t[11:8] t[7:0]
//
//   id = the motor id, p/v/t with the same ranges as the command (the last field is the
//   measured torque; actuators that report current are configured with a torque range that
//   makes the reply a torque).
//
// Special commands, 8 bytes FF FF FF FF FF FF FF xx: xx = FC enter motor mode, FD exit motor
// mode, FE set the current position as zero.
//
// Quantisation (both directions). A field of b bits has N = 2^b − 1 steps over [min, max]:
//   encode: u = round((x − min) · N / (max − min)), ties away from zero (upwards), x clamped to
//           [min, max] first — so decode(encode(x)) is the representable value nearest to x;
//   decode: x = min + u · (max − min) / N, with decode(N) = max exactly.
// encode(decode(u)) == u for every u (double arithmetic; the error is ~1e-11 counts). The
// mini-cheetah firmware truncates instead of rounding; against it our encoder is biased by at most
// half a step, which is why rounding was chosen: the actuator sees the nearest value we can send.
//
// Every function here is pure and allocation-free.
// @note real-time safe (no heap, no locks, no exceptions, no system calls).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "protocol/can/can_frame.hpp"

namespace imp::proto::mit {

inline constexpr unsigned kPositionBits = 16;
inline constexpr unsigned kVelocityBits = 12;
inline constexpr unsigned kGainBits = 12;
inline constexpr unsigned kTorqueBits = 12;
inline constexpr std::size_t kCommandLength = 8;  ///< command payload [bytes]
inline constexpr std::size_t kReplyLength = 6;    ///< reply payload [bytes]

static_assert(kPositionBits + kVelocityBits + 2 * kGainBits + kTorqueBits == 8 * kCommandLength,
              "the command's fields fill its 8 bytes exactly");
static_assert(8 + kPositionBits + kVelocityBits + kTorqueBits == 8 * kReplyLength,
              "the reply's id and fields fill its 6 bytes exactly");

/// Largest count of a field of `bits` bits.
[[nodiscard]] constexpr std::uint32_t max_count(unsigned bits) {
  return (1U << bits) - 1U;
}

/// The ranges an actuator maps its fields onto. They must match the actuator's firmware
/// (its P_MIN … T_MAX constants); they come from the actuator configuration.
/// Defaults: the mini-cheetah firmware's.
struct ActuatorScaling {
  double p_min_rad = -12.5;
  double p_max_rad = 12.5;
  double v_min_rad_s = -65.0;
  double v_max_rad_s = 65.0;
  double kp_min_nm_rad = 0.0;
  double kp_max_nm_rad = 500.0;
  double kd_min_nm_s_rad = 0.0;
  double kd_max_nm_s_rad = 5.0;
  double t_min_nm = -18.0;
  double t_max_nm = 18.0;
};

/// Why a scaling is unusable, or nullptr when it is fine: every bound finite, min < max,
/// kp_min = kd_min = 0 (so that a zero-gain frame exists), and p, v, t ranges containing 0
/// (so that a zero set point / zero torque frame exists). Configuration time.
[[nodiscard]] const char* scaling_problem(const ActuatorScaling& s);

/// An impedance command in actuator units (motor side).
struct Command {
  double p_rad = 0.0;
  double v_rad_s = 0.0;
  double kp_nm_rad = 0.0;
  double kd_nm_s_rad = 0.0;
  double t_nm = 0.0;
};

/// A reply in actuator units (motor side).
struct Reply {
  std::uint8_t motor_id = 0;
  double p_rad = 0.0;
  double v_rad_s = 0.0;
  double t_nm = 0.0;
};

/// The raw integer fields of a command (p: 16 bits, the others 12 bits).
struct CommandCounts {
  std::uint16_t p = 0;
  std::uint16_t v = 0;
  std::uint16_t kp = 0;
  std::uint16_t kd = 0;
  std::uint16_t t = 0;
  friend constexpr bool operator==(const CommandCounts&, const CommandCounts&) = default;
};

/// The raw fields of a reply.
struct ReplyCounts {
  std::uint8_t motor_id = 0;
  std::uint16_t p = 0;
  std::uint16_t v = 0;
  std::uint16_t t = 0;
  friend constexpr bool operator==(const ReplyCounts&, const ReplyCounts&) = default;
};

/// Bits of EncodeResult::saturated_fields.
enum FieldBit : std::uint8_t {
  kFieldP = 1U << 0,
  kFieldV = 1U << 1,
  kFieldKp = 1U << 2,
  kFieldKd = 1U << 3,
  kFieldT = 1U << 4,
};

enum class EncodeStatus : std::uint8_t {
  kOk = 0,     ///< every field within its range
  kSaturated,  ///< at least one field was beyond its range and was clamped to it
  kNonFinite,  ///< a NaN/Inf input: a zero-torque, zero-gain frame was encoded instead
};

struct [[nodiscard]] EncodeResult {
  EncodeStatus status = EncodeStatus::kOk;
  std::uint8_t saturated_fields = 0;  ///< FieldBit mask of the clamped (or non-finite) fields
  [[nodiscard]] constexpr bool ok() const { return status == EncodeStatus::kOk; }
};

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kNotStandardData,  ///< an extended, remote or error frame
  kWrongLength,      ///< command not 8 bytes, or reply shorter than 6
  kSpecial,          ///< a command frame that is one of the special commands
};

enum class SpecialCommand : std::uint8_t {
  kEnterMotorMode = 0xFC,
  kExitMotorMode = 0xFD,
  kSetZero = 0xFE,
};

// ---- bit packing (exact, constexpr) ---------------------------------------------------------

/// Packs counts into the 8 command bytes. @pre p < 2^16, the others < 2^12 (higher bits dropped).
[[nodiscard]] constexpr std::array<std::uint8_t, kCommandLength> pack_command(
    const CommandCounts& c) {
  return {static_cast<std::uint8_t>(c.p >> 8),
          static_cast<std::uint8_t>(c.p & 0xFFU),
          static_cast<std::uint8_t>((c.v >> 4) & 0xFFU),
          static_cast<std::uint8_t>(((c.v & 0xFU) << 4) | ((c.kp >> 8) & 0xFU)),
          static_cast<std::uint8_t>(c.kp & 0xFFU),
          static_cast<std::uint8_t>((c.kd >> 4) & 0xFFU),
          static_cast<std::uint8_t>(((c.kd & 0xFU) << 4) | ((c.t >> 8) & 0xFU)),
          static_cast<std::uint8_t>(c.t & 0xFFU)};
}

[[nodiscard]] constexpr CommandCounts unpack_command(std::span<const std::uint8_t, 8> b) {
  CommandCounts c;
  c.p = static_cast<std::uint16_t>((b[0] << 8) | b[1]);
  c.v = static_cast<std::uint16_t>((b[2] << 4) | (b[3] >> 4));
  c.kp = static_cast<std::uint16_t>(((b[3] & 0xFU) << 8) | b[4]);
  c.kd = static_cast<std::uint16_t>((b[5] << 4) | (b[6] >> 4));
  c.t = static_cast<std::uint16_t>(((b[6] & 0xFU) << 8) | b[7]);
  return c;
}

/// Packs a reply's fields into its 6 bytes. @pre p < 2^16, v and t < 2^12.
[[nodiscard]] constexpr std::array<std::uint8_t, kReplyLength> pack_reply(const ReplyCounts& r) {
  return {r.motor_id,
          static_cast<std::uint8_t>(r.p >> 8),
          static_cast<std::uint8_t>(r.p & 0xFFU),
          static_cast<std::uint8_t>((r.v >> 4) & 0xFFU),
          static_cast<std::uint8_t>(((r.v & 0xFU) << 4) | ((r.t >> 8) & 0xFU)),
          static_cast<std::uint8_t>(r.t & 0xFFU)};
}

[[nodiscard]] constexpr ReplyCounts unpack_reply(std::span<const std::uint8_t, 6> b) {
  ReplyCounts r;
  r.motor_id = b[0];
  r.p = static_cast<std::uint16_t>((b[1] << 8) | b[2]);
  r.v = static_cast<std::uint16_t>((b[3] << 4) | (b[4] >> 4));
  r.t = static_cast<std::uint16_t>(((b[4] & 0xFU) << 8) | b[5]);
  return r;
}

// The layouts, proved at compile time on distinct nibbles.
static_assert(pack_command({0x1234, 0x567, 0x89A, 0xBCD, 0xEF0}) ==
              std::array<std::uint8_t, 8>{0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0});
static_assert(pack_reply({0x7F, 0x1234, 0x567, 0x89A}) ==
              std::array<std::uint8_t, 6>{0x7F, 0x12, 0x34, 0x56, 0x78, 0x9A});
static_assert(unpack_command(std::span<const std::uint8_t, 8>(pack_command({0xFEDC, 0xBA9, 0x876,
                                                                            0x543, 0x210}))) ==
              CommandCounts{0xFEDC, 0xBA9, 0x876, 0x543, 0x210});
static_assert(unpack_reply(std::span<const std::uint8_t, 6>(
                  pack_reply({3, 0xA55A, 0x0F0, 0xF0F}))) == ReplyCounts{3, 0xA55A, 0x0F0, 0xF0F});

// ---- quantisation -------------------------------------------------------------------------

/// x ∈ [x_min, x_max] → count in [0, 2^bits − 1], rounding to nearest (see the file comment).
/// Values beyond the range are clamped and set `*saturated` (values exactly at a bound are not
/// saturated). @pre x finite, x_min < x_max, 1 ≤ bits ≤ 16.
[[nodiscard]] std::uint16_t to_counts(double x, double x_min, double x_max, unsigned bits,
                                      bool* saturated = nullptr);

/// count → value: x_min + u·(x_max − x_min)/(2^bits − 1); u = 2^bits − 1 gives x_max exactly.
/// @pre x_min < x_max, 1 ≤ bits ≤ 16; u is masked to `bits` bits.
[[nodiscard]] double from_counts(std::uint32_t u, double x_min, double x_max, unsigned bits);

/// Quantisation step of a field [its unit per count].
[[nodiscard]] double step(double x_min, double x_max, unsigned bits);

// ---- commands (host side encodes, actuator emulation decodes) ------------------------------

/// Quantises a command. Out-of-range fields are clamped (kSaturated, with their bits). A NaN
/// or Inf in any field gives kNonFinite and the safe counts: p and v nearest 0, kp = kd = 0,
/// t nearest 0 Nm (|t| ≤ half a torque step, 4.4 mNm for ±18 Nm). A command that would
/// produce a special-command bit pattern (every field at its maximum, t at 0xFFC..0xFFE) gets
/// kd lowered by one count and is reported as kd saturated, so a saturated command can never
/// switch the actuator's mode or move its zero.
/// @pre scaling_problem(s) == nullptr.
EncodeResult encode_command(const Command& command, const ActuatorScaling& s,
                            CommandCounts& counts);

/// encode_command and pack into a standard data frame with identifier `motor_id` (11 bits).
EncodeResult encode_command_frame(std::uint32_t motor_id, const Command& command,
                                  const ActuatorScaling& s, CanFrame& frame);

/// The counts → actuator units.
[[nodiscard]] Command command_from_counts(const CommandCounts& counts, const ActuatorScaling& s);

/// Decodes a command frame (what an actuator does). kSpecial for a special command (see
/// special_command_of), kWrongLength unless exactly 8 bytes.
[[nodiscard]] DecodeStatus decode_command_frame(const CanFrame& frame, const ActuatorScaling& s,
                                                Command& command);

/// The zero-torque, zero-gain frame (what a NaN/Inf command encodes to).
[[nodiscard]] CanFrame safe_command_frame(std::uint32_t motor_id, const ActuatorScaling& s);

// ---- special commands ---------------------------------------------------------------------

[[nodiscard]] constexpr CanFrame make_special_frame(std::uint32_t motor_id, SpecialCommand c) {
  const std::array<std::uint8_t, 8> bytes{0xFF, 0xFF, 0xFF, 0xFF,
                                          0xFF, 0xFF, 0xFF, static_cast<std::uint8_t>(c)};
  return make_standard_frame(motor_id, bytes);
}

/// The special command a frame carries, if it is one (8 bytes, FF×7 then FC/FD/FE).
[[nodiscard]] constexpr std::optional<SpecialCommand> special_command_of(const CanFrame& frame) {
  if (!frame.is_standard_data() || frame.len != kCommandLength) return std::nullopt;
  for (std::size_t i = 0; i < 7; ++i) {
    if (frame.data[i] != 0xFF) return std::nullopt;
  }
  switch (frame.data[7]) {
    case 0xFC:
      return SpecialCommand::kEnterMotorMode;
    case 0xFD:
      return SpecialCommand::kExitMotorMode;
    case 0xFE:
      return SpecialCommand::kSetZero;
    default:
      return std::nullopt;
  }
}

static_assert(special_command_of(make_special_frame(1, SpecialCommand::kSetZero)) ==
              SpecialCommand::kSetZero);

// ---- replies (actuator emulation encodes, host side decodes) -------------------------------

/// Reads the id and raw fields of a reply: kNotStandardData, kWrongLength if shorter than 6
/// bytes (longer replies — some firmwares append temperature and error bytes — are accepted and
/// their extra bytes ignored).
[[nodiscard]] DecodeStatus parse_reply(const CanFrame& frame, ReplyCounts& counts);

/// The raw reply fields → actuator units.
[[nodiscard]] Reply reply_from_counts(const ReplyCounts& counts, const ActuatorScaling& s);

/// parse_reply + reply_from_counts.
[[nodiscard]] DecodeStatus decode_reply_frame(const CanFrame& frame, const ActuatorScaling& s,
                                              Reply& reply);

/// Quantises a reply (what an actuator sends) into a 6-byte frame with identifier `can_id`.
/// Clamps out-of-range fields; NaN/Inf fields encode as the count nearest 0 (kNonFinite).
EncodeResult encode_reply_frame(std::uint32_t can_id, const Reply& reply, const ActuatorScaling& s,
                                CanFrame& frame);

}  // namespace imp::proto::mit
