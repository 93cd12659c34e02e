// A small typed layer over the project's one configuration format (TOML).
//
// Every configurable struct declares its keys once, in a `bind(config::Section&, T&)` function
// next to the struct; the struct's member initialisers are the defaults (the one place they
// live). The same bind function is used to read a file (Reader: unknown keys, wrong types and
// out-of-range values are errors naming the file, the key and the value), to write the current
// values back as TOML (Writer) and to generate the reference tables in docs/ (Documenter).
//
//   struct Gains { double k_normal = 400.0; };
//   void bind(config::Section& s, Gains& g) {
//     s.number("k_normal", g.k_normal, {0.0, 1e5}, "N/m", "stiffness along the surface normal");
//   }
//   Gains g;  config::load_file("gains.toml", [&](config::Section& s) { bind(s, g); });
//
// Not for the real-time path: reading allocates and may throw.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imp::config {

/// Closed interval of accepted values.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

struct IntRange {
  std::int64_t min = std::numeric_limits<std::int64_t>::min();
  std::int64_t max = std::numeric_limits<std::int64_t>::max();
};

/// One problem found in a configuration file.
struct Issue {
  std::string file;     ///< file name as given, or "<string>"
  std::string key;      ///< dotted key path, e.g. "camera.intrinsics.fx"
  std::string value;    ///< the offending value as written, or empty
  std::string message;  ///< what is wrong and what was expected
  [[nodiscard]] std::string to_string() const;
};

/// Thrown by load_file/load_string when a file cannot be read or has any issue.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Issue> issues);
  [[nodiscard]] const std::vector<Issue>& issues() const { return issues_; }

 private:
  std::vector<Issue> issues_;
};

class Section;
using Body = std::function<void(Section&)>;

/// The interface a bind() function talks to. Each call declares one key with its type, limits,
/// unit and documentation; the implementation reads, writes or documents it.
class Section {
 public:
  virtual ~Section() = default;

  virtual void number(std::string_view key, double& value, Range range, std::string_view unit,
                      std::string_view doc) = 0;
  virtual void integer(std::string_view key, std::int64_t& value, IntRange range,
                       std::string_view doc) = 0;
  virtual void boolean(std::string_view key, bool& value, std::string_view doc) = 0;
  /// A free-form string. `is_path`: resolved relative to the file's directory when read.
  virtual void string(std::string_view key, std::string& value, std::string_view doc,
                      bool is_path = false) = 0;
  /// A string from a fixed set of names.
  virtual void choice(std::string_view key, std::string& value,
                      std::span<const std::string_view> allowed, std::string_view doc) = 0;
  /// A fixed-length array of numbers, e.g. a position [x, y, z].
  virtual void numbers(std::string_view key, std::span<double> values, Range range,
                       std::string_view unit, std::string_view doc) = 0;
  /// A variable-length array of numbers with min_count..max_count entries.
  virtual void number_list(std::string_view key, std::vector<double>& values,
                           std::size_t min_count, std::size_t max_count, Range range,
                           std::string_view unit, std::string_view doc) = 0;
  /// A nested table [key].
  virtual void table(std::string_view key, const Body& body, std::string_view doc) = 0;
  /// An array of tables [[key]]: `count` is the number of entries (read: set from the file;
  /// write/document: used as given), `entry(i, s)` binds entry i.
  virtual void table_array(std::string_view key, std::size_t& count, std::size_t max_count,
                           const std::function<void(std::size_t, Section&)>& entry,
                           std::string_view doc) = 0;

  /// Records a problem with an already read value (a cross-field check, say).
  virtual void fail(std::string_view key, std::string_view message) = 0;
  /// True when values are being read from a file (cross-field checks only make sense then).
  [[nodiscard]] virtual bool reading() const { return false; }

  // ---- convenience wrappers ----
  template <class Int>
  void integer_as(std::string_view key, Int& value, IntRange range, std::string_view doc) {
    std::int64_t v = static_cast<std::int64_t>(value);
    integer(key, v, range, doc);
    value = static_cast<Int>(v);
  }

  /// An enum bound by name: `names` maps each enumerator to its spelling in files.
  template <class E, std::size_t N>
  void enumeration(std::string_view key, E& value,
                   const std::array<std::pair<E, std::string_view>, N>& names,
                   std::string_view doc) {
    std::array<std::string_view, N> allowed{};
    std::string current;
    for (std::size_t i = 0; i < N; ++i) {
      allowed[i] = names[i].second;
      if (names[i].first == value) current = std::string(names[i].second);
    }
    choice(key, current, allowed, doc);
    for (std::size_t i = 0; i < N; ++i) {
      if (names[i].second == current) value = names[i].first;
    }
  }
};

/// Reads `file` and binds it; throws ConfigError listing every issue found (an unreadable file,
/// a syntax error, unknown keys, wrong types, out-of-range values).
void load_file(const std::string& file, const Body& bind);
/// Same for text in memory; `name` stands for the file name in messages.
void load_string(std::string_view text, std::string_view name, const Body& bind,
                 const std::string& base_dir = ".");

/// The current values as TOML text, with each key's documentation as a comment.
[[nodiscard]] std::string to_toml(const Body& bind);

/// A Markdown reference of every key (key, type, default, range, unit, meaning).
[[nodiscard]] std::string to_markdown(const Body& bind);

}  // namespace imp::config
