#include "shared/auth/hmac.hpp"

#include <sys/stat.h>

#include <bit>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/params.h>

namespace imp::auth {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

}  // namespace

std::optional<Key> parse_key_hex(std::string_view text, std::string* error) {
  while (!text.empty() && is_space(text.front()))
    text.remove_prefix(1);
  while (!text.empty() && is_space(text.back()))
    text.remove_suffix(1);
  const auto set = [&](const std::string& e) {
    if (error != nullptr) *error = e;
    return std::nullopt;
  };
  if (text.size() % 2 != 0 || text.size() < 2 * kMinKeyBytes || text.size() > 2 * kMaxKeyBytes) {
    return set("a key is " + std::to_string(2 * kMinKeyBytes) + ".." +
               std::to_string(2 * kMaxKeyBytes) + " hex digits, got " +
               std::to_string(text.size()) + " characters");
  }
  Key key;
  for (std::size_t i = 0; i < text.size(); i += 2) {
    const int hi = hex_value(text[i]);
    const int lo = hex_value(text[i + 1]);
    if (hi < 0 || lo < 0) return set("not a hex digit at character " + std::to_string(i + 1));
    key.bytes[i / 2] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  key.size = text.size() / 2;
  return key;
}

std::optional<Key> load_key_file(const std::string& path, std::string* error) {
  const auto set = [&](const std::string& e) {
    if (error != nullptr) *error = "key file " + path + ": " + e;
    return std::nullopt;
  };
  struct stat st {};
  if (stat(path.c_str(), &st) != 0)
    return set("cannot be read (" + std::string(strerror(errno)) + ")");
  if (!S_ISREG(st.st_mode)) return set("is not a regular file");
  if ((st.st_mode & 077) != 0) {
    return set("is accessible by group or others (mode " + std::to_string((st.st_mode >> 6) & 7) +
               std::to_string((st.st_mode >> 3) & 7) + std::to_string(st.st_mode & 7) +
               "); run chmod 600");
  }
  if (st.st_size > 1024)
    return set("is too large for a key (" + std::to_string(st.st_size) + " bytes)");
  std::ifstream in(path, std::ios::binary);
  if (!in) return set("cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string e;
  auto key = parse_key_hex(ss.str(), &e);
  if (!key) return set(e);
  return key;
}

struct HmacSha256::Impl {
  EVP_MAC* mac = nullptr;
  EVP_MAC_CTX* ctx = nullptr;
  Key key;
};

HmacSha256::HmacSha256(const Key& key) : impl_(new Impl) {
  impl_->key = key;
  impl_->mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
  if (impl_->mac != nullptr) impl_->ctx = EVP_MAC_CTX_new(impl_->mac);
  if (impl_->ctx == nullptr) {
    EVP_MAC_free(impl_->mac);
    delete impl_;
    throw std::runtime_error("auth: OpenSSL has no HMAC");
  }
  reset();
}

HmacSha256::~HmacSha256() {
  OPENSSL_cleanse(impl_->key.bytes.data(), impl_->key.bytes.size());
  EVP_MAC_CTX_free(impl_->ctx);
  EVP_MAC_free(impl_->mac);
  delete impl_;
}

void HmacSha256::reset() {
  char digest[] = "SHA256";
  OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0),
                         OSSL_PARAM_construct_end()};
  if (EVP_MAC_init(impl_->ctx, impl_->key.bytes.data(), impl_->key.size, params) != 1) {
    throw std::runtime_error("auth: HMAC-SHA256 initialisation failed");
  }
}

void HmacSha256::update(std::span<const std::uint8_t> bytes) {
  if (!bytes.empty()) (void)EVP_MAC_update(impl_->ctx, bytes.data(), bytes.size());
}

void HmacSha256::update_u16(std::uint16_t v) {
  const std::uint8_t b[2] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8)};
  update(b);
}
void HmacSha256::update_u32(std::uint32_t v) {
  std::uint8_t b[4];
  for (int i = 0; i < 4; ++i)
    b[i] = static_cast<std::uint8_t>(v >> (8 * i));
  update(b);
}
void HmacSha256::update_u64(std::uint64_t v) {
  std::uint8_t b[8];
  for (int i = 0; i < 8; ++i)
    b[i] = static_cast<std::uint8_t>(v >> (8 * i));
  update(b);
}
void HmacSha256::update_f32(float v) {
  update_u32(std::bit_cast<std::uint32_t>(v));
}
void HmacSha256::update_f64(double v) {
  update_u64(std::bit_cast<std::uint64_t>(v));
}
void HmacSha256::update_f64s(std::span<const double> v) {
  if constexpr (std::endian::native == std::endian::little) {
    update(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(v.data()),
                                         v.size_bytes()));
  } else {
    for (double d : v)
      update_f64(d);
  }
}

Tag HmacSha256::finish() {
  Tag tag{};
  std::size_t n = 0;
  if (EVP_MAC_final(impl_->ctx, tag.data(), &n, tag.size()) != 1 || n != tag.size()) {
    throw std::runtime_error("auth: HMAC-SHA256 finalisation failed");
  }
  reset();
  return tag;
}

Tag hmac_sha256(const Key& key, std::span<const std::uint8_t> bytes) {
  HmacSha256 h(key);
  h.update(bytes);
  return h.finish();
}

bool tags_equal(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  if (a.size() != b.size()) return false;
  return CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

bool ReplayGuard::accept(std::uint64_t counter) {
  if (counter == 0 || counter <= last_) return false;
  last_ = counter;
  return true;
}

std::uint64_t next_counter(std::uint64_t previous) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const auto now = static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ULL +
                   static_cast<std::uint64_t>(ts.tv_nsec);
  return now > previous ? now : previous + 1;
}

}  // namespace imp::auth
