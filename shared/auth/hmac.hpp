// Authentication of the commands that move the robot (docs/security.md): HMAC-SHA256 (OpenSSL
// libcrypto) over a message's canonical content and a counter, a key file, and replay counters.
//
//   Key           32..64 secret bytes, loaded from a key file (64..128 hex digits, one line;
//                 the file must not be readable by group or others)
//   HmacSha256    incremental MAC: update() with the fields in a fixed order, then finish()
//   ReplayGuard   accepts a counter only when it is strictly above the last accepted one
//
// Everything is for the I/O threads (OpenSSL allocates): never call it from the control tick.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace imp::auth {

inline constexpr std::size_t kTagBytes = 32;
inline constexpr std::size_t kMinKeyBytes = 32;
inline constexpr std::size_t kMaxKeyBytes = 64;

using Tag = std::array<std::uint8_t, kTagBytes>;

struct Key {
  std::array<std::uint8_t, kMaxKeyBytes> bytes{};
  std::size_t size = 0;
  [[nodiscard]] std::span<const std::uint8_t> view() const { return {bytes.data(), size}; }
};

/// Parses hex text (whitespace around it ignored) into a key. Returns nullopt and sets `error`
/// when the text is not 64..128 hex digits.
[[nodiscard]] std::optional<Key> parse_key_hex(std::string_view text, std::string* error);

/// Loads a key file. Rejects (nullopt + `error` naming the file and the problem) a missing or
/// unreadable file, a file readable or writable by group/others (mode & 077), and bad content.
[[nodiscard]] std::optional<Key> load_key_file(const std::string& path, std::string* error);

/// Incremental HMAC-SHA256. Values are fed little-endian so host and target agree whatever the
/// compiler's layout.
class HmacSha256 {
 public:
  explicit HmacSha256(const Key& key);
  ~HmacSha256();
  HmacSha256(const HmacSha256&) = delete;
  HmacSha256& operator=(const HmacSha256&) = delete;

  /// Starts a new message with the same key.
  void reset();
  void update(std::span<const std::uint8_t> bytes);
  void update_u8(std::uint8_t v) { update(std::span<const std::uint8_t>(&v, 1)); }
  void update_u16(std::uint16_t v);
  void update_u32(std::uint32_t v);
  void update_u64(std::uint64_t v);
  void update_i64(std::int64_t v) { update_u64(static_cast<std::uint64_t>(v)); }
  void update_f32(float v);
  void update_f64(double v);
  void update_f64s(std::span<const double> v);
  [[nodiscard]] Tag finish();

 private:
  struct Impl;
  Impl* impl_;
};

/// One-shot HMAC-SHA256 of `bytes` (RFC 4231 test vectors in the tests).
[[nodiscard]] Tag hmac_sha256(const Key& key, std::span<const std::uint8_t> bytes);

/// Constant-time comparison of two tags.
[[nodiscard]] bool tags_equal(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b);

/// Rejects replays: a counter is accepted once and only when it is above every counter accepted
/// before. Counter 0 is never valid (it marks an unauthenticated message).
class ReplayGuard {
 public:
  /// True (and remembers `counter`) when it is fresh; false for a replay or 0.
  [[nodiscard]] bool accept(std::uint64_t counter);
  [[nodiscard]] std::uint64_t last() const { return last_; }
  void reset() { last_ = 0; }

 private:
  std::uint64_t last_ = 0;
};

/// A fresh counter for a writer: CLOCK_REALTIME in ns, forced strictly above `previous`, so that
/// it keeps increasing across restarts of the writing process (docs/security.md).
[[nodiscard]] std::uint64_t next_counter(std::uint64_t previous);

}  // namespace imp::auth
