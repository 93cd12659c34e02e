#include "protocol/can/mit_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace imp::proto::mit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct FieldSpec {
  const char* name;
  unsigned bits;
  double lo;
  double hi;
};

// Ranges of every field of the default scaling plus awkward ones: asymmetric, tiny, huge.
std::vector<FieldSpec> field_specs() {
  const ActuatorScaling s;
  return {
      {"p", kPositionBits, s.p_min_rad, s.p_max_rad},
      {"v", kVelocityBits, s.v_min_rad_s, s.v_max_rad_s},
      {"kp", kGainBits, s.kp_min_nm_rad, s.kp_max_nm_rad},
      {"kd", kGainBits, s.kd_min_nm_s_rad, s.kd_max_nm_s_rad},
      {"t", kTorqueBits, s.t_min_nm, s.t_max_nm},
      {"p asymmetric", kPositionBits, -3.7, 95.1},
      {"t tiny", kTorqueBits, -1e-3, 2e-3},
      {"v huge", kVelocityBits, -1e6, 3e5},
  };
}

TEST(MitQuantisation, EncodeOfDecodeIsTheIdentityForEveryCountOfEveryField) {
  for (const FieldSpec& f : field_specs()) {
    const std::uint32_t n = max_count(f.bits);
    std::uint32_t mismatches = 0;
    for (std::uint32_t u = 0; u <= n; ++u) {
      bool saturated = true;
      const double x = from_counts(u, f.lo, f.hi, f.bits);
      if (to_counts(x, f.lo, f.hi, f.bits, &saturated) != u || saturated) ++mismatches;
    }
    EXPECT_EQ(mismatches, 0u) << f.name;
  }
}

TEST(MitQuantisation, DecodeSpansTheRangeExactlyAtBothEnds) {
  for (const FieldSpec& f : field_specs()) {
    EXPECT_EQ(from_counts(0, f.lo, f.hi, f.bits), f.lo) << f.name;
    EXPECT_EQ(from_counts(max_count(f.bits), f.lo, f.hi, f.bits), f.hi) << f.name;
    const double q = step(f.lo, f.hi, f.bits);
    EXPECT_NEAR(from_counts(1, f.lo, f.hi, f.bits) - f.lo, q, 1e-9 * q) << f.name;
  }
}

TEST(MitQuantisation, DecodeOfEncodeIsTheNearestRepresentableValue) {
  std::mt19937_64 rng(20240611);
  for (const FieldSpec& f : field_specs()) {
    std::uniform_real_distribution<double> dist(f.lo, f.hi);
    const double q = step(f.lo, f.hi, f.bits);
    int worse_than_neighbour = 0;
    double worst_error = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const double x = dist(rng);
      const std::uint16_t u = to_counts(x, f.lo, f.hi, f.bits);
      const double err = std::abs(from_counts(u, f.lo, f.hi, f.bits) - x);
      worst_error = std::max(worst_error, err);
      for (int d : {-1, 1}) {
        const std::int64_t w = static_cast<std::int64_t>(u) + d;
        if (w < 0 || w > static_cast<std::int64_t>(max_count(f.bits))) continue;
        const double other =
            std::abs(from_counts(static_cast<std::uint32_t>(w), f.lo, f.hi, f.bits) - x);
        if (other < err - 1e-12 * q) ++worse_than_neighbour;
      }
    }
    EXPECT_EQ(worse_than_neighbour, 0) << f.name;
    EXPECT_LE(worst_error, 0.5 * q * (1.0 + 1e-9)) << f.name;
    EXPECT_GT(worst_error, 0.45 * q) << f.name << ": 20000 samples should nearly reach half a step";
  }
}

TEST(MitQuantisation, RoundsHalfwayValuesUpAndOthersToNearest) {
  // A range where counts are whole numbers: step 1.
  EXPECT_EQ(to_counts(2.4, 0.0, 4095.0, 12), 2);
  EXPECT_EQ(to_counts(2.5, 0.0, 4095.0, 12), 3);
  EXPECT_EQ(to_counts(2.6, 0.0, 4095.0, 12), 3);
  // The firmware would truncate 2.6 to 2; we do not.
}

TEST(MitQuantisation, ValuesAtTheLimitsAreNotSaturatedAndBeyondThemAreClamped) {
  for (const FieldSpec& f : field_specs()) {
    const std::uint32_t n = max_count(f.bits);
    bool sat = true;
    EXPECT_EQ(to_counts(f.lo, f.lo, f.hi, f.bits, &sat), 0u) << f.name;
    EXPECT_FALSE(sat) << f.name;
    sat = true;
    EXPECT_EQ(to_counts(f.hi, f.lo, f.hi, f.bits, &sat), n) << f.name;
    EXPECT_FALSE(sat) << f.name;
    const double just_above = std::nextafter(f.hi, kInf);
    const double just_below = std::nextafter(f.lo, -kInf);
    EXPECT_EQ(to_counts(just_above, f.lo, f.hi, f.bits, &sat), n) << f.name;
    EXPECT_TRUE(sat) << f.name;
    EXPECT_EQ(to_counts(just_below, f.lo, f.hi, f.bits, &sat), 0u) << f.name;
    EXPECT_TRUE(sat) << f.name;
    EXPECT_EQ(to_counts(1e300, f.lo, f.hi, f.bits, &sat), n) << f.name;
    EXPECT_TRUE(sat) << f.name;
    EXPECT_EQ(to_counts(-1e300, f.lo, f.hi, f.bits, &sat), 0u) << f.name;
    EXPECT_TRUE(sat) << f.name;
  }
}

TEST(MitPacking, EveryValueOfEveryCommandFieldSurvivesPackAndUnpack) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> any12(0, 4095);
  std::uniform_int_distribution<int> any16(0, 65535);
  int failures = 0;
  for (std::uint32_t u = 0; u <= 65535; ++u) {
    CommandCounts c{static_cast<std::uint16_t>(u), static_cast<std::uint16_t>(any12(rng)),
                    static_cast<std::uint16_t>(any12(rng)), static_cast<std::uint16_t>(any12(rng)),
                    static_cast<std::uint16_t>(any12(rng))};
    if (unpack_command(pack_command(c)) != c) ++failures;
  }
  for (int field = 0; field < 4; ++field) {
    for (std::uint16_t u = 0; u <= 4095; ++u) {
      CommandCounts c{
          static_cast<std::uint16_t>(any16(rng)), static_cast<std::uint16_t>(any12(rng)),
          static_cast<std::uint16_t>(any12(rng)), static_cast<std::uint16_t>(any12(rng)),
          static_cast<std::uint16_t>(any12(rng))};
      std::uint16_t* fields[] = {&c.v, &c.kp, &c.kd, &c.t};
      *fields[field] = u;
      if (unpack_command(pack_command(c)) != c) ++failures;
    }
  }
  EXPECT_EQ(failures, 0);
}

TEST(MitPacking, EveryValueOfEveryReplyFieldSurvivesPackAndUnpack) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> any12(0, 4095);
  int failures = 0;
  for (std::uint32_t u = 0; u <= 65535; ++u) {
    const ReplyCounts r{static_cast<std::uint8_t>(u & 0xFF), static_cast<std::uint16_t>(u),
                        static_cast<std::uint16_t>(any12(rng)),
                        static_cast<std::uint16_t>(any12(rng))};
    if (unpack_reply(pack_reply(r)) != r) ++failures;
  }
  for (std::uint16_t u = 0; u <= 4095; ++u) {
    const ReplyCounts a{3, 0x1234, u, static_cast<std::uint16_t>(any12(rng))};
    const ReplyCounts b{4, 0x4321, static_cast<std::uint16_t>(any12(rng)), u};
    if (unpack_reply(pack_reply(a)) != a) ++failures;
    if (unpack_reply(pack_reply(b)) != b) ++failures;
  }
  EXPECT_EQ(failures, 0);
}

TEST(MitCommand, EncodesAKnownCommandToTheFirmwareByteLayout) {
  // Counts by hand: p = round(13.5·65535/25) = 35389 = 0x8A3D; v = 62·4095/130 = 1953 = 0x7A1;
  // kp = 100·4095/500 = 819 = 0x333; kd = 2·4095/5 = 1638 = 0x666;
  // t = round(13.5·4095/36) = round(1535.625) = 1536 = 0x600.
  CanFrame frame;
  const EncodeResult r =
      encode_command_frame(0x03, Command{1.0, -3.0, 100.0, 2.0, -4.5}, ActuatorScaling{}, frame);
  EXPECT_EQ(r.status, EncodeStatus::kOk);
  EXPECT_EQ(r.saturated_fields, 0);
  EXPECT_EQ(frame.can_id, 0x03u);
  EXPECT_EQ(frame.len, 8);
  const std::array<std::uint8_t, 8> expected{0x8A, 0x3D, 0x7A, 0x13, 0x33, 0x66, 0x66, 0x00};
  EXPECT_EQ(frame.data, expected);
}

TEST(MitCommand, EveryCountOfEveryFieldSurvivesEncodeAndDecodeThroughAFrame) {
  const ActuatorScaling s;
  int failures = 0;
  auto check = [&](const CommandCounts& c) {
    const Command decoded = command_from_counts(c, s);
    CommandCounts again;
    const EncodeResult r = encode_command(decoded, s, again);
    if (again != c || r.status != EncodeStatus::kOk) {
      // The one pattern the encoder refuses on purpose (it reads as a special command).
      const bool special = c.p == 0xFFFF && c.v == 0xFFF && c.kp == 0xFFF && c.kd == 0xFFF &&
                           c.t >= 0xFFC && c.t <= 0xFFE;
      if (!special) ++failures;
    }
    CanFrame frame;
    (void)encode_command_frame(5, decoded, s, frame);
    Command from_frame;
    if (decode_command_frame(frame, s, from_frame) == DecodeStatus::kOk) {
      if (from_frame.p_rad != decoded.p_rad || from_frame.t_nm != decoded.t_nm) ++failures;
    }
  };
  for (std::uint32_t u = 0; u <= 0xFFFF; ++u)
    check({static_cast<std::uint16_t>(u), 7, 0, 9, 0x800});
  for (std::uint16_t u = 0; u <= 0xFFF; ++u) {
    check({0x1234, u, 0, 0, 0x800});
    check({0x1234, 0x800, u, 0, 0x800});
    check({0x1234, 0x800, 0, u, 0x800});
    check({0x1234, 0x800, 0, 0, u});
  }
  EXPECT_EQ(failures, 0);
}

TEST(MitCommand, OutOfRangeFieldsAreClampedAndFlaggedOneByOne) {
  const ActuatorScaling s;
  struct Case {
    Command c;
    std::uint8_t bit;
  };
  const Case cases[] = {
      {{13.0, 0, 0, 0, 0}, kFieldP},   {{0, -70.0, 0, 0, 0}, kFieldV},
      {{0, 0, 501.0, 0, 0}, kFieldKp}, {{0, 0, 0, -0.1, 0}, kFieldKd},
      {{0, 0, 0, 0, 18.5}, kFieldT},
  };
  for (const Case& k : cases) {
    CommandCounts counts;
    const EncodeResult r = encode_command(k.c, s, counts);
    EXPECT_EQ(r.status, EncodeStatus::kSaturated);
    EXPECT_EQ(r.saturated_fields, k.bit);
  }
  CommandCounts counts;
  const EncodeResult all = encode_command({-99.0, 99.0, 1e4, 1e4, -99.0}, s, counts);
  EXPECT_EQ(all.saturated_fields, kFieldP | kFieldV | kFieldKp | kFieldKd | kFieldT);
  EXPECT_EQ(counts, (CommandCounts{0, 0xFFF, 0xFFF, 0xFFF, 0}));
  // Exactly at the limits: not saturated.
  const EncodeResult edge = encode_command({12.5, -65.0, 500.0, 5.0, 18.0}, s, counts);
  EXPECT_EQ(edge.status, EncodeStatus::kOk);
  EXPECT_EQ(counts, (CommandCounts{0xFFFF, 0, 0xFFF, 0xFFF, 0xFFF}));
}

TEST(MitCommand, NanOrInfInAnyFieldEncodesTheZeroTorqueZeroGainFrame) {
  const ActuatorScaling s;
  const CanFrame safe = safe_command_frame(2, s);
  const double bad_values[] = {kNaN, kInf, -kInf};
  for (int field = 0; field < 5; ++field) {
    for (double bad : bad_values) {
      Command c{1.0, 2.0, 300.0, 4.0, 10.0};  // a command that would move the joint hard
      double* fields[] = {&c.p_rad, &c.v_rad_s, &c.kp_nm_rad, &c.kd_nm_s_rad, &c.t_nm};
      *fields[field] = bad;
      CanFrame frame;
      const EncodeResult r = encode_command_frame(2, c, s, frame);
      EXPECT_EQ(r.status, EncodeStatus::kNonFinite) << "field " << field;
      EXPECT_EQ(r.saturated_fields, 1U << field) << "field " << field;
      EXPECT_EQ(frame, safe) << "field " << field;
    }
  }
  Command decoded;
  ASSERT_EQ(decode_command_frame(safe, s, decoded), DecodeStatus::kOk);
  EXPECT_EQ(decoded.kp_nm_rad, 0.0);
  EXPECT_EQ(decoded.kd_nm_s_rad, 0.0);
  EXPECT_LE(std::abs(decoded.t_nm), 0.5 * step(s.t_min_nm, s.t_max_nm, kTorqueBits) + 1e-12);
  EXPECT_GT(std::abs(decoded.t_nm), 0.0) << "±18 Nm over 4095 steps has no exact zero";
  EXPECT_LE(std::abs(decoded.t_nm), 0.0044);
}

TEST(MitCommand, ASaturatedCommandNeverReadsAsASpecialCommand) {
  const ActuatorScaling s;
  const double t_hi = s.t_max_nm;
  const double q = step(s.t_min_nm, s.t_max_nm, kTorqueBits);
  for (int k = 0; k < 4; ++k) {  // t at counts 0xFFC, 0xFFD, 0xFFE, 0xFFF
    CanFrame frame;
    const double t = t_hi - (3 - k) * q;
    const EncodeResult r = encode_command_frame(1, {100.0, 100.0, 1e4, 1e4, t}, s, frame);
    EXPECT_FALSE(special_command_of(frame).has_value()) << "t count " << 0xFFC + k;
    EXPECT_NE(r.saturated_fields & kFieldKd, 0) << "t count " << 0xFFC + k;
    Command c;
    EXPECT_EQ(decode_command_frame(frame, s, c), DecodeStatus::kOk);
  }
  // Only the three special patterns lose one kd count.
  CommandCounts counts;
  (void)encode_command({100.0, 100.0, 1e4, 1e4, t_hi - 3 * q}, s, counts);
  EXPECT_EQ(counts.kd, 0xFFE);
  (void)encode_command({100.0, 100.0, 1e4, 1e4, t_hi}, s, counts);
  EXPECT_EQ(counts.kd, 0xFFF);
}

TEST(MitSpecial, SpecialFramesAreSevenFFsAndTheirCode) {
  const struct {
    SpecialCommand c;
    std::uint8_t last;
  } cases[] = {{SpecialCommand::kEnterMotorMode, 0xFC},
               {SpecialCommand::kExitMotorMode, 0xFD},
               {SpecialCommand::kSetZero, 0xFE}};
  for (const auto& k : cases) {
    const CanFrame f = make_special_frame(0x7, k.c);
    EXPECT_EQ(f.can_id, 0x7u);
    EXPECT_EQ(f.len, 8);
    const std::array<std::uint8_t, 8> expected{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, k.last};
    EXPECT_EQ(f.data, expected);
    EXPECT_EQ(special_command_of(f), k.c);
    Command c;
    EXPECT_EQ(decode_command_frame(f, ActuatorScaling{}, c), DecodeStatus::kSpecial);
  }
  CanFrame not_special = make_special_frame(1, SpecialCommand::kSetZero);
  not_special.data[7] = 0xFF;
  EXPECT_FALSE(special_command_of(not_special).has_value());
  not_special = make_special_frame(1, SpecialCommand::kSetZero);
  not_special.data[3] = 0xFE;
  EXPECT_FALSE(special_command_of(not_special).has_value());
  not_special = make_special_frame(1, SpecialCommand::kSetZero);
  not_special.len = 7;
  EXPECT_FALSE(special_command_of(not_special).has_value());
}

TEST(MitCommand, DecodeRejectsWrongLengthAndNonDataFrames) {
  const ActuatorScaling s;
  CanFrame f;
  (void)encode_command_frame(1, Command{}, s, f);
  Command c;
  f.len = 6;
  EXPECT_EQ(decode_command_frame(f, s, c), DecodeStatus::kWrongLength);
  f.len = 8;
  f.can_id |= kCanEffFlag;
  EXPECT_EQ(decode_command_frame(f, s, c), DecodeStatus::kNotStandardData);
  f.can_id = 1 | kCanRtrFlag;
  EXPECT_EQ(decode_command_frame(f, s, c), DecodeStatus::kNotStandardData);
}

TEST(MitReply, DecodesAKnownReply) {
  // id 4, p = 0x8000, v = 0x7FF, t = 0x9FF with the default ranges.
  const std::array<std::uint8_t, 6> bytes{0x04, 0x80, 0x00, 0x7F, 0xF9, 0xFF};
  const CanFrame f = make_standard_frame(0x000, bytes);
  Reply r;
  ASSERT_EQ(decode_reply_frame(f, ActuatorScaling{}, r), DecodeStatus::kOk);
  EXPECT_EQ(r.motor_id, 4);
  EXPECT_NEAR(r.p_rad, -12.5 + 0x8000 * 25.0 / 65535.0, 1e-12);
  EXPECT_NEAR(r.p_rad, 1.9074e-4, 1e-7);
  EXPECT_NEAR(r.v_rad_s, -65.0 + 0x7FF * 130.0 / 4095.0, 1e-12);
  EXPECT_NEAR(r.t_nm, -18.0 + 0x9FF * 36.0 / 4095.0, 1e-12);
  EXPECT_NEAR(r.t_nm, 4.4967, 1e-4);
}

TEST(MitReply, EveryCountSurvivesReplyEncodeAndDecode) {
  const ActuatorScaling s;
  int failures = 0;
  auto check = [&](const ReplyCounts& c) {
    const Reply value = reply_from_counts(c, s);
    CanFrame f;
    const EncodeResult e = encode_reply_frame(0, value, s, f);
    ReplyCounts back;
    if (e.status != EncodeStatus::kOk || parse_reply(f, back) != DecodeStatus::kOk || back != c) {
      ++failures;
    }
  };
  for (std::uint32_t u = 0; u <= 0xFFFF; ++u)
    check({9, static_cast<std::uint16_t>(u), 0x123, 0x456});
  for (std::uint16_t u = 0; u <= 0xFFF; ++u) {
    check({9, 0x4000, u, 0x456});
    check({9, 0x4000, 0x123, u});
  }
  EXPECT_EQ(failures, 0);
}

TEST(MitReply, AcceptsLongerRepliesAndRejectsShortOrNonDataOnes) {
  const ActuatorScaling s;
  CanFrame f;
  (void)encode_reply_frame(0, Reply{2, 1.0, 2.0, 3.0}, s, f);
  EXPECT_EQ(f.len, 6);
  Reply r;
  f.len = 8;  // firmware that appends temperature and an error code
  EXPECT_EQ(decode_reply_frame(f, s, r), DecodeStatus::kOk);
  EXPECT_NEAR(r.t_nm, 3.0, 0.5 * step(s.t_min_nm, s.t_max_nm, kTorqueBits));
  f.len = 5;
  EXPECT_EQ(decode_reply_frame(f, s, r), DecodeStatus::kWrongLength);
  f.len = 6;
  f.can_id = kCanErrFlag | can_error::kBusOff;
  EXPECT_EQ(decode_reply_frame(f, s, r), DecodeStatus::kNotStandardData);
}

TEST(MitReply, NonFiniteReplyFieldsEncodeAsZeroAndAreReported) {
  const ActuatorScaling s;
  CanFrame f;
  const EncodeResult e = encode_reply_frame(0, Reply{1, kNaN, 1.0, -kInf}, s, f);
  EXPECT_EQ(e.status, EncodeStatus::kNonFinite);
  EXPECT_EQ(e.saturated_fields, kFieldP | kFieldT);
  Reply r;
  ASSERT_EQ(decode_reply_frame(f, s, r), DecodeStatus::kOk);
  EXPECT_LE(std::abs(r.p_rad), 0.5 * step(s.p_min_rad, s.p_max_rad, kPositionBits) + 1e-12);
  EXPECT_NEAR(r.v_rad_s, 1.0, 0.5 * step(s.v_min_rad_s, s.v_max_rad_s, kVelocityBits));
}

TEST(MitScaling, RejectsRangesWithoutZeroGainOrZeroTorqueOrThatAreEmpty) {
  EXPECT_EQ(scaling_problem(ActuatorScaling{}), nullptr);
  ActuatorScaling s;
  s.kp_min_nm_rad = 1.0;
  EXPECT_NE(scaling_problem(s), nullptr);
  s = {};
  s.kd_min_nm_s_rad = 0.5;
  EXPECT_NE(scaling_problem(s), nullptr);
  s = {};
  s.t_min_nm = 1.0;
  EXPECT_NE(scaling_problem(s), nullptr);
  s = {};
  s.p_max_rad = s.p_min_rad;
  EXPECT_NE(scaling_problem(s), nullptr);
  s = {};
  s.v_max_rad_s = kNaN;
  EXPECT_NE(scaling_problem(s), nullptr);
}

}  // namespace
}  // namespace imp::proto::mit
