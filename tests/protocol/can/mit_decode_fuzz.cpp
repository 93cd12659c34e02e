// libFuzzer target of the MIT-protocol CAN decoder (protocol/can/mit_frame.hpp): every input is
// a sequence of 16-byte SocketCAN frame images, as the bus hands them over (any identifier,
// flags, length byte and payload). Each frame goes through the reply and command decoders and the
// special-command check. Checked: no crash, no UB, no out-of-bounds read; a decoded reply lies
// in the scaling's range and is finite; a decoded command re-encodes to the same payload; a
// special command is only ever recognised in an 8-byte standard data frame of FF×7 FC/FD/FE.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "protocol/can/mit_frame.hpp"

namespace {

using namespace imp::proto;

void require(bool ok) {
  if (!ok) std::abort();
}

bool within(double x, double lo, double hi) {
  return std::isfinite(x) && x >= lo && x <= hi;
}

void check_frame(const CanFrame& frame, const mit::ActuatorScaling& s) {
  mit::Reply reply;
  if (mit::decode_reply_frame(frame, s, reply) == mit::DecodeStatus::kOk) {
    require(frame.is_standard_data() && frame.len >= 6);
    require(within(reply.p_rad, s.p_min_rad, s.p_max_rad));
    require(within(reply.v_rad_s, s.v_min_rad_s, s.v_max_rad_s));
    require(within(reply.t_nm, s.t_min_nm, s.t_max_nm));
  }
  mit::Command command;
  const mit::DecodeStatus cs = mit::decode_command_frame(frame, s, command);
  if (cs == mit::DecodeStatus::kOk) {
    require(frame.is_standard_data() && frame.len == mit::kCommandLength);
    CanFrame again;
    const mit::EncodeResult r = mit::encode_command_frame(frame.id(), command, s, again);
    (void)r;
    require(std::memcmp(again.data.data(), frame.data.data(), mit::kCommandLength) == 0);
  }
  if (const auto special = mit::special_command_of(frame)) {
    require(cs == mit::DecodeStatus::kSpecial);
    require(frame.is_standard_data() && frame.len == mit::kCommandLength);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mit::ActuatorScaling kDefault{};
  static const mit::ActuatorScaling kNarrow{-3.0, 3.0, -10.0, 10.0, 0.0, 50.0, 0.0, 2.0, -4.0, 4.0};
  static_assert(sizeof(CanFrame) == 16, "a SocketCAN frame image is 16 bytes");
  for (std::size_t off = 0; off + sizeof(CanFrame) <= size; off += sizeof(CanFrame)) {
    CanFrame frame;
    std::memcpy(&frame, data + off, sizeof(CanFrame));
    check_frame(frame, kDefault);
    check_frame(frame, kNarrow);
  }
  return 0;
}
