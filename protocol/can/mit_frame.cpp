#include "protocol/can/mit_frame.hpp"

#include <cmath>

namespace imp::proto::mit {
namespace {

bool finite_range(double lo, double hi) {
  return std::isfinite(lo) && std::isfinite(hi) && lo < hi;
}

bool contains_zero(double lo, double hi) {
  return lo <= 0.0 && 0.0 <= hi;
}

// Clamps, flags and quantises one field; a non-finite x gives the count nearest 0 and sets
// `non_finite`.
std::uint16_t field(double x, double lo, double hi, unsigned bits, FieldBit bit,
                    std::uint8_t& saturated, bool& non_finite) {
  if (!std::isfinite(x)) {
    non_finite = true;
    saturated = static_cast<std::uint8_t>(saturated | bit);
    return to_counts(0.0, lo, hi, bits);
  }
  bool sat = false;
  const std::uint16_t u = to_counts(x, lo, hi, bits, &sat);
  if (sat) saturated = static_cast<std::uint8_t>(saturated | bit);
  return u;
}

CommandCounts safe_counts(const ActuatorScaling& s) {
  CommandCounts c;
  c.p = to_counts(0.0, s.p_min_rad, s.p_max_rad, kPositionBits);
  c.v = to_counts(0.0, s.v_min_rad_s, s.v_max_rad_s, kVelocityBits);
  c.kp = to_counts(0.0, s.kp_min_nm_rad, s.kp_max_nm_rad, kGainBits);
  c.kd = to_counts(0.0, s.kd_min_nm_s_rad, s.kd_max_nm_s_rad, kGainBits);
  c.t = to_counts(0.0, s.t_min_nm, s.t_max_nm, kTorqueBits);
  return c;
}

// True when the packed command would read as FF×7 followed by FC, FD or FE.
bool looks_special(const CommandCounts& c) {
  return c.p == 0xFFFF && c.v == 0xFFF && c.kp == 0xFFF && c.kd == 0xFFF && c.t >= 0xFFC &&
         c.t <= 0xFFE;
}

}  // namespace

const char* scaling_problem(const ActuatorScaling& s) {
  if (!finite_range(s.p_min_rad, s.p_max_rad)) return "p range must be finite with min < max";
  if (!finite_range(s.v_min_rad_s, s.v_max_rad_s)) return "v range must be finite with min < max";
  if (!finite_range(s.kp_min_nm_rad, s.kp_max_nm_rad)) {
    return "kp range must be finite with min < max";
  }
  if (!finite_range(s.kd_min_nm_s_rad, s.kd_max_nm_s_rad)) {
    return "kd range must be finite with min < max";
  }
  if (!finite_range(s.t_min_nm, s.t_max_nm)) return "t range must be finite with min < max";
  if (s.kp_min_nm_rad != 0.0) return "kp min must be 0 so that a zero-gain frame exists";
  if (s.kd_min_nm_s_rad != 0.0) return "kd min must be 0 so that a zero-gain frame exists";
  if (!contains_zero(s.p_min_rad, s.p_max_rad)) return "p range must contain 0";
  if (!contains_zero(s.v_min_rad_s, s.v_max_rad_s)) return "v range must contain 0";
  if (!contains_zero(s.t_min_nm, s.t_max_nm)) {
    return "t range must contain 0 so that a zero-torque frame exists";
  }
  return nullptr;
}

std::uint16_t to_counts(double x, double x_min, double x_max, unsigned bits, bool* saturated) {
  const std::uint32_t n = max_count(bits);
  bool sat = false;
  std::uint32_t u = 0;
  if (!(x_max > x_min)) {
    u = 0;  // precondition violated: a defined, harmless answer instead of UB
  } else if (x <= x_min) {
    sat = x < x_min;
    u = 0;
  } else if (x >= x_max) {
    sat = x > x_max;
    u = n;
  } else {
    // scaled ∈ (0, n); floor(scaled + 0.5) rounds to nearest, ties upwards.
    const double scaled = (x - x_min) * (static_cast<double>(n) / (x_max - x_min));
    const double r = std::floor(scaled + 0.5);
    u = r >= static_cast<double>(n) ? n : static_cast<std::uint32_t>(r);
  }
  if (saturated != nullptr) *saturated = sat;
  return static_cast<std::uint16_t>(u);
}

double from_counts(std::uint32_t u, double x_min, double x_max, unsigned bits) {
  const std::uint32_t n = max_count(bits);
  u &= n;
  if (u == n) return x_max;
  return x_min + static_cast<double>(u) * ((x_max - x_min) / static_cast<double>(n));
}

double step(double x_min, double x_max, unsigned bits) {
  return (x_max - x_min) / static_cast<double>(max_count(bits));
}

EncodeResult encode_command(const Command& command, const ActuatorScaling& s,
                            CommandCounts& counts) {
  EncodeResult result;
  bool non_finite = false;
  CommandCounts c;
  c.p = field(command.p_rad, s.p_min_rad, s.p_max_rad, kPositionBits, kFieldP,
              result.saturated_fields, non_finite);
  c.v = field(command.v_rad_s, s.v_min_rad_s, s.v_max_rad_s, kVelocityBits, kFieldV,
              result.saturated_fields, non_finite);
  c.kp = field(command.kp_nm_rad, s.kp_min_nm_rad, s.kp_max_nm_rad, kGainBits, kFieldKp,
               result.saturated_fields, non_finite);
  c.kd = field(command.kd_nm_s_rad, s.kd_min_nm_s_rad, s.kd_max_nm_s_rad, kGainBits, kFieldKd,
               result.saturated_fields, non_finite);
  c.t = field(command.t_nm, s.t_min_nm, s.t_max_nm, kTorqueBits, kFieldT, result.saturated_fields,
              non_finite);
  if (non_finite) {
    counts = safe_counts(s);
    result.status = EncodeStatus::kNonFinite;
    return result;
  }
  if (looks_special(c)) {
    c.kd = static_cast<std::uint16_t>(c.kd - 1U);
    result.saturated_fields = static_cast<std::uint8_t>(result.saturated_fields | kFieldKd);
  }
  counts = c;
  result.status = result.saturated_fields != 0 ? EncodeStatus::kSaturated : EncodeStatus::kOk;
  return result;
}

EncodeResult encode_command_frame(std::uint32_t motor_id, const Command& command,
                                  const ActuatorScaling& s, CanFrame& frame) {
  CommandCounts counts;
  const EncodeResult result = encode_command(command, s, counts);
  frame = make_standard_frame(motor_id, pack_command(counts));
  return result;
}

Command command_from_counts(const CommandCounts& counts, const ActuatorScaling& s) {
  Command c;
  c.p_rad = from_counts(counts.p, s.p_min_rad, s.p_max_rad, kPositionBits);
  c.v_rad_s = from_counts(counts.v, s.v_min_rad_s, s.v_max_rad_s, kVelocityBits);
  c.kp_nm_rad = from_counts(counts.kp, s.kp_min_nm_rad, s.kp_max_nm_rad, kGainBits);
  c.kd_nm_s_rad = from_counts(counts.kd, s.kd_min_nm_s_rad, s.kd_max_nm_s_rad, kGainBits);
  c.t_nm = from_counts(counts.t, s.t_min_nm, s.t_max_nm, kTorqueBits);
  return c;
}

DecodeStatus decode_command_frame(const CanFrame& frame, const ActuatorScaling& s,
                                  Command& command) {
  if (!frame.is_standard_data()) return DecodeStatus::kNotStandardData;
  if (frame.len != kCommandLength) return DecodeStatus::kWrongLength;
  if (special_command_of(frame).has_value()) return DecodeStatus::kSpecial;
  const std::span<const std::uint8_t, 8> bytes(frame.data.data(), 8);
  command = command_from_counts(unpack_command(bytes), s);
  return DecodeStatus::kOk;
}

CanFrame safe_command_frame(std::uint32_t motor_id, const ActuatorScaling& s) {
  return make_standard_frame(motor_id, pack_command(safe_counts(s)));
}

DecodeStatus parse_reply(const CanFrame& frame, ReplyCounts& counts) {
  if (!frame.is_standard_data()) return DecodeStatus::kNotStandardData;
  if (frame.len < kReplyLength || frame.len > kCanMaxDataLength) {
    return DecodeStatus::kWrongLength;
  }
  counts = unpack_reply(std::span<const std::uint8_t, 6>(frame.data.data(), 6));
  return DecodeStatus::kOk;
}

Reply reply_from_counts(const ReplyCounts& counts, const ActuatorScaling& s) {
  Reply r;
  r.motor_id = counts.motor_id;
  r.p_rad = from_counts(counts.p, s.p_min_rad, s.p_max_rad, kPositionBits);
  r.v_rad_s = from_counts(counts.v, s.v_min_rad_s, s.v_max_rad_s, kVelocityBits);
  r.t_nm = from_counts(counts.t, s.t_min_nm, s.t_max_nm, kTorqueBits);
  return r;
}

DecodeStatus decode_reply_frame(const CanFrame& frame, const ActuatorScaling& s, Reply& reply) {
  ReplyCounts counts;
  const DecodeStatus status = parse_reply(frame, counts);
  if (status == DecodeStatus::kOk) reply = reply_from_counts(counts, s);
  return status;
}

EncodeResult encode_reply_frame(std::uint32_t can_id, const Reply& reply, const ActuatorScaling& s,
                                CanFrame& frame) {
  EncodeResult result;
  bool non_finite = false;
  ReplyCounts c;
  c.motor_id = reply.motor_id;
  c.p = field(reply.p_rad, s.p_min_rad, s.p_max_rad, kPositionBits, kFieldP,
              result.saturated_fields, non_finite);
  c.v = field(reply.v_rad_s, s.v_min_rad_s, s.v_max_rad_s, kVelocityBits, kFieldV,
              result.saturated_fields, non_finite);
  c.t = field(reply.t_nm, s.t_min_nm, s.t_max_nm, kTorqueBits, kFieldT, result.saturated_fields,
              non_finite);
  frame = make_standard_frame(can_id, pack_reply(c));
  if (non_finite) {
    result.status = EncodeStatus::kNonFinite;
  } else if (result.saturated_fields != 0) {
    result.status = EncodeStatus::kSaturated;
  }
  return result;
}

}  // namespace imp::proto::mit
