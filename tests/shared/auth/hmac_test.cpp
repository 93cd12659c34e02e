// HMAC-SHA256 against RFC 4231, key files (format and permissions), replay counters.
#include "shared/auth/hmac.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace imp::auth {
namespace {

std::string hex(const Tag& t) {
  std::string s;
  char b[3];
  for (std::uint8_t x : t) {
    std::snprintf(b, sizeof b, "%02x", x);
    s += b;
  }
  return s;
}

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Hmac, MatchesRfc4231TestCases1And2) {
  Key k1;
  k1.size = 20;
  k1.bytes.fill(0);
  for (std::size_t i = 0; i < 20; ++i)
    k1.bytes[i] = 0x0b;
  EXPECT_EQ(hex(hmac_sha256(k1, bytes("Hi There"))),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  Key k2;
  k2.size = 4;
  std::memcpy(k2.bytes.data(), "Jefe", 4);
  EXPECT_EQ(hex(hmac_sha256(k2, bytes("what do ya want for nothing?"))),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(Hmac, IncrementalEqualsOneShotAndResets) {
  Key k;
  k.size = 32;
  for (std::size_t i = 0; i < 32; ++i)
    k.bytes[i] = static_cast<std::uint8_t>(i);
  HmacSha256 h(k);
  h.update(bytes("hello "));
  h.update(bytes("world"));
  const Tag a = h.finish();
  EXPECT_EQ(a, hmac_sha256(k, bytes("hello world")));
  h.update(bytes("hello world"));  // finish() starts a new message
  EXPECT_EQ(h.finish(), a);
  h.update_u32(0x04030201u);  // little-endian
  const std::uint8_t le[4] = {1, 2, 3, 4};
  EXPECT_EQ(h.finish(), hmac_sha256(k, le));
}

TEST(Hmac, TagsCompareEqualOnlyWhenIdentical) {
  Tag a{}, b{};
  a[5] = 1;
  EXPECT_FALSE(tags_equal(a, b));
  b[5] = 1;
  EXPECT_TRUE(tags_equal(a, b));
  EXPECT_FALSE(tags_equal(std::span<const std::uint8_t>(a.data(), 31), b));
}

TEST(KeyFile, ParsesHexAndRejectsBadText) {
  std::string err;
  const std::string good(64, 'a');
  auto k = parse_key_hex("  " + good + "\n", &err);
  ASSERT_TRUE(k.has_value()) << err;
  EXPECT_EQ(k->size, 32U);
  EXPECT_EQ(k->bytes[0], 0xaa);
  EXPECT_FALSE(parse_key_hex(std::string(62, 'a'), &err).has_value());
  EXPECT_NE(err.find("hex digits"), std::string::npos) << err;
  EXPECT_FALSE(parse_key_hex(std::string(63, 'a') + "g", &err).has_value());
  EXPECT_NE(err.find("character 63"), std::string::npos) << err;
  EXPECT_FALSE(parse_key_hex(std::string(130, 'a'), &err).has_value());
}

TEST(KeyFile, RefusesFilesOthersCanRead) {
  char path[] = "/tmp/imp_key_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const std::string text = std::string(64, '1') + "\n";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  std::string err;
  ASSERT_EQ(chmod(path, 0600), 0);
  auto k = load_key_file(path, &err);
  ASSERT_TRUE(k.has_value()) << err;
  EXPECT_EQ(k->bytes[31], 0x11);
  ASSERT_EQ(chmod(path, 0644), 0);
  EXPECT_FALSE(load_key_file(path, &err).has_value());
  EXPECT_NE(err.find("chmod 600"), std::string::npos) << err;
  EXPECT_NE(err.find(path), std::string::npos) << "the message names the file";
  unlink(path);
  EXPECT_FALSE(load_key_file(path, &err).has_value());
  EXPECT_NE(err.find("cannot be read"), std::string::npos) << err;
}

TEST(ReplayGuard, AcceptsOnlyIncreasingNonZeroCounters) {
  ReplayGuard g;
  EXPECT_FALSE(g.accept(0));
  EXPECT_TRUE(g.accept(5));
  EXPECT_FALSE(g.accept(5));
  EXPECT_FALSE(g.accept(4));
  EXPECT_TRUE(g.accept(6));
  EXPECT_EQ(g.last(), 6U);
}

TEST(ReplayGuard, NextCounterIncreasesEvenWhenTheClockDoesNot) {
  const std::uint64_t a = next_counter(0);
  EXPECT_GT(a, 1'600'000'000ULL * 1'000'000'000ULL) << "wall-clock nanoseconds";
  EXPECT_EQ(next_counter(~0ULL - 1), ~0ULL);
  std::uint64_t c = a;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t n = next_counter(c);
    ASSERT_GT(n, c);
    c = n;
  }
}

}  // namespace
}  // namespace imp::auth
