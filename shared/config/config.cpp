#include "shared/config/config.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>

namespace imp::config::detail {
// Thrown by a failed toml++ internal check (see below); parse_text turns it into a ConfigError.
struct TomlCheckFailed {
  const char* check;
};
[[noreturn]] void toml_check_failed(const char* check);
void toml_check_failed(const char* check) { throw TomlCheckFailed{check}; }
}  // namespace imp::config::detail

// toml++ 3.3 checks the assumptions of its parser with TOML_ASSERT in debug builds only, and in
// release builds turns many of them into optimiser assumptions (TOML_ASSERT_ASSUME): undefined
// behaviour when malformed text breaks one, and task_config_fuzz keeps finding such text. Here
// every check stays on in every build and a failed one throws, so malformed text is a ConfigError
// in release and debug builds alike. Only this file includes toml++.
#pragma push_macro("NDEBUG")
#undef NDEBUG
#define TOML_ASSERT(expr) \
  ((expr) ? static_cast<void>(0) : ::imp::config::detail::toml_check_failed(#expr))
#include <toml++/toml.h>
#pragma pop_macro("NDEBUG")

namespace imp::config {
namespace {

std::string join_key(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

std::string format_number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os << std::setprecision(12) << v;
  std::string s = os.str();
  return s;
}

std::string toml_number(double v) {
  std::string s = format_number(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
  return s;
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// A value as it appears in a message. Written here rather than with toml++'s formatter, whose
// width estimate (toml++ 3.3) converts a negative log10 to size_t for values below 1 — undefined
// behaviour the fuzzer found.
void describe_into(const toml::node& n, std::string& out) {
  if (out.size() > 80) return;
  if (auto v = n.as_string()) {
    out += quote(v->get());
  } else if (auto i = n.as_integer()) {
    out += std::to_string(i->get());
  } else if (auto f = n.as_floating_point()) {
    out += format_number(f->get());
  } else if (auto b = n.as_boolean()) {
    out += b->get() ? "true" : "false";
  } else if (auto a = n.as_array()) {
    out += '[';
    for (std::size_t k = 0; k < a->size() && out.size() <= 80; ++k) {
      if (k > 0) out += ", ";
      describe_into(*a->get(k), out);
    }
    out += ']';
  } else if (n.is_table()) {
    out += "{...}";
  } else {
    out += "a date or time";
  }
}

std::string describe_node(const toml::node& n) {
  std::string text;
  describe_into(n, text);
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

// Whether the table header starting at text[i] == '[' starts every key with a bare-key character
// or a quote: toml++ 3.3 assumes so (TOML_ASSERT_ASSUME, undefined behaviour in release builds)
// and meets "[#", "[=", "[a.]" … unchecked (found by task_config_fuzz).
bool header_keys_start_well(std::string_view text, std::size_t i) {
  const auto bare = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
  };
  std::size_t j = i + 1;
  if (j < text.size() && text[j] == '[') ++j;
  for (bool first = true;; first = false) {
    while (j < text.size() && (text[j] == ' ' || text[j] == '\t'))
      ++j;
    if (j >= text.size()) return true;  // unterminated: the parser reports it
    const char c = text[j];
    if (c == '"' || c == '\'') {
      ++j;
      while (j < text.size() && text[j] != c && text[j] != '\n')
        j += text[j] == '\\' ? 2 : 1;
      ++j;
    } else if (bare(c)) {
      while (j < text.size() && bare(text[j]))
        ++j;
    } else {
      return first && c == ']';  // "[]": the parser's own "blank bare key" error
    }
    while (j < text.size() && (text[j] == ' ' || text[j] == '\t'))
      ++j;
    if (j >= text.size() || text[j] != '.') return true;
    ++j;
  }
}

// The inputs on which toml++ 3.3 has undefined behaviour, rejected before it sees them (all found
// by task_config_fuzz):
// - it reaches __builtin_unreachable when its whitespace test meets some non-ASCII characters
//   (U+00A1…U+0499 among them) where it looks for whitespace — between tokens, and in its error
//   paths inside malformed strings. Non-ASCII text is therefore accepted in comments only (where
//   the parser skips to the line end; to_toml writes units and symbols there);
// - it fails an assertion on a NUL in a table header: control characters are accepted nowhere
//   (as the TOML specification says);
// - it assumes a table header's keys start well (header_keys_start_well);
// - it assumes (TOML_ASSERT_ASSUME) that an array element does not start with '}', as in
//   "k = [}".
// Each is an error naming the place of the first such byte. The string/comment tracking below
// follows TOML's rules for basic, literal and multi-line strings.
std::optional<std::string> parser_hazard(std::string_view text) {
  enum class In { kCode, kComment, kBasic, kLiteral, kMultiBasic, kMultiLiteral };
  constexpr std::string_view kTripleQuote = "\"\"\"";
  constexpr std::string_view kTripleApostrophe = "'''";
  In in = In::kCode;
  std::size_t line = 1, column = 1;
  bool line_blank = true;  // only blanks so far on this line (a '[' here opens a table header)
  std::string open;        // the arrays '[' and inline tables '{' open at this point, innermost last
  const auto at = [&](std::size_t i, std::string_view what) {
    return text.substr(i, what.size()) == what;
  };
  const auto escape = [&](std::size_t i) {
    return text[i] == '\\' && i + 1 < text.size() && text[i + 1] != '\n';
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const auto byte = static_cast<unsigned char>(c);
    const auto place = [&] {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", byte);
      return "byte " + std::string(hex) + " at line " + std::to_string(line) + ", column " +
             std::to_string(column);
    };
    if (byte >= 0x80 && in != In::kComment) {
      return place() + ": non-ASCII text is accepted only in comments";
    }
    // TOML allows no control character but tab (and CR LF line ends) anywhere; toml++ 3.3
    // trips an assertion on a NUL in a table header, so they are caught here first.
    if ((byte < 0x20 && c != '\t' && c != '\n' && c != '\r') || byte == 0x7F) {
      return place() + ": control characters are not allowed in TOML";
    }
    std::size_t skip = 0;  // further bytes consumed with this one
    switch (in) {
      case In::kCode:
        if (c == '[' && line_blank && open.empty()) {
          if (!header_keys_start_well(text, i)) {
            return "table header at line " + std::to_string(line) + ", column " +
                   std::to_string(column) + ": expected a key after '[' or '.'";
          }
        } else if (c == '[' || c == '{') {
          open.push_back(c);
        } else if (c == ']' || c == '}') {
          if (c == '}' && !open.empty() && open.back() == '[') {
            return "'}' at line " + std::to_string(line) + ", column " + std::to_string(column) +
                   ": an array is open here, not an inline table";
          }
          if (!open.empty()) open.pop_back();
        }
        if (c != ' ' && c != '\t') line_blank = false;
        if (c == '#') {
          in = In::kComment;
        } else if (at(i, kTripleQuote)) {
          in = In::kMultiBasic;
          skip = 2;
        } else if (at(i, kTripleApostrophe)) {
          in = In::kMultiLiteral;
          skip = 2;
        } else if (c == '"') {
          in = In::kBasic;
        } else if (c == '\'') {
          in = In::kLiteral;
        }
        break;
      case In::kComment:
        if (c == '\n') in = In::kCode;
        break;
      case In::kBasic:
        if (escape(i)) {
          skip = 1;
        } else if (c == '"' || c == '\n') {
          in = In::kCode;
        }
        break;
      case In::kLiteral:
        if (c == '\'' || c == '\n') in = In::kCode;
        break;
      case In::kMultiBasic:
        if (escape(i)) {
          skip = 1;
        } else if (at(i, kTripleQuote)) {
          in = In::kCode;
          skip = 2;
        }
        break;
      case In::kMultiLiteral:
        if (at(i, kTripleApostrophe)) {
          in = In::kCode;
          skip = 2;
        }
        break;
    }
    for (std::size_t k = 0; k <= skip && i + k < text.size(); ++k) {
      if (text[i + k] == '\n') {
        ++line;
        column = 1;
        line_blank = true;
      } else {
        ++column;
      }
    }
    i += skip;
  }
  return std::nullopt;
}

toml::table parse_text(std::string_view text, const std::string& name) {
  if (auto problem = parser_hazard(text))
    throw ConfigError({{name, "", "", *problem}});
  try {
    return toml::parse(text, name);
  } catch (const detail::TomlCheckFailed& e) {
    throw ConfigError({{name, "", "",
                        std::string("malformed TOML: the parser stopped on its internal check '") +
                            e.check + "'"}});
  } catch (const toml::parse_error& e) {
    throw ConfigError(
        {{name, "", "",
          "syntax error at line " + std::to_string(e.source().begin.line) + ", column " +
              std::to_string(e.source().begin.column) + ": " + std::string(e.description())}});
  }
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

std::string range_text(Range r) {
  return "[" + format_number(r.min) + ", " + format_number(r.max) + "]";
}

std::optional<double> as_number(const toml::node& n) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

struct Context {
  std::string file;
  std::string base_dir;
  std::vector<Issue> issues;
};

// ---- Reader ------------------------------------------------------------------------------------
class Reader final : public Section {
 public:
  Reader(const toml::table& table, std::string prefix, Context& ctx)
      : table_(table), prefix_(std::move(prefix)), ctx_(ctx) {}

  bool reading() const override { return true; }

  void number(std::string_view key, double& value, Range range, std::string_view unit,
              std::string_view) override {
    const toml::node* n = find(key);
    if (!n) return;
    auto v = as_number(*n);
    if (!v) return wrong_type(key, *n, "a number");
    if (!check_range(key, *n, *v, range, unit)) return;
    value = *v;
  }

  void integer(std::string_view key, std::int64_t& value, IntRange range,
               std::string_view) override {
    const toml::node* n = find(key);
    if (!n) return;
    auto i = n->as_integer();
    if (!i) return wrong_type(key, *n, "an integer");
    const std::int64_t v = i->get();
    if (v < range.min || v > range.max) {
      issue(key, describe_node(*n),
            "out of range: expected an integer in [" + std::to_string(range.min) + ", " +
                std::to_string(range.max) + "]");
      return;
    }
    value = v;
  }

  void boolean(std::string_view key, bool& value, std::string_view) override {
    const toml::node* n = find(key);
    if (!n) return;
    auto b = n->as_boolean();
    if (!b) return wrong_type(key, *n, "a boolean (true or false)");
    value = b->get();
  }

  void string(std::string_view key, std::string& value, std::string_view, bool is_path) override {
    const toml::node* n = find(key);
    if (!n) return;
    auto s = n->as_string();
    if (!s) return wrong_type(key, *n, "a string");
    value = s->get();
    if (is_path && !value.empty() && !std::filesystem::path(value).is_absolute()) {
      value = (std::filesystem::path(ctx_.base_dir) / value).lexically_normal().string();
    }
  }

  void choice(std::string_view key, std::string& value, std::span<const std::string_view> allowed,
              std::string_view) override {
    const toml::node* n = find(key);
    if (!n) return;
    auto s = n->as_string();
    if (!s) return wrong_type(key, *n, "a string");
    for (auto a : allowed) {
      if (a == s->get()) {
        value = s->get();
        return;
      }
    }
    std::string list;
    for (auto a : allowed)
      list += (list.empty() ? "" : ", ") + quote(a);
    issue(key, describe_node(*n), "not one of the accepted values: " + list);
  }

  void numbers(std::string_view key, std::span<double> values, Range range, std::string_view unit,
               std::string_view) override {
    const toml::node* n = find(key);
    if (!n) return;
    auto a = n->as_array();
    if (!a) return wrong_type(key, *n, "an array of " + std::to_string(values.size()) + " numbers");
    if (a->size() != values.size()) {
      issue(key, describe_node(*n),
            "expected exactly " + std::to_string(values.size()) + " numbers, found " +
                std::to_string(a->size()));
      return;
    }
    std::vector<double> tmp(values.size());
    for (std::size_t i = 0; i < a->size(); ++i) {
      auto v = as_number(*a->get(i));
      if (!v) return wrong_type(key, *n, "an array of numbers");
      if (!check_range(key, *n, *v, range, unit)) return;
      tmp[i] = *v;
    }
    std::copy(tmp.begin(), tmp.end(), values.begin());
  }

  void number_list(std::string_view key, std::vector<double>& values, std::size_t min_count,
                   std::size_t max_count, Range range, std::string_view unit,
                   std::string_view) override {
    const toml::node* n = find(key);
    if (!n) return;
    auto a = n->as_array();
    if (!a) return wrong_type(key, *n, "an array of numbers");
    if (a->size() < min_count || a->size() > max_count) {
      issue(key, describe_node(*n),
            "expected " + std::to_string(min_count) + " to " + std::to_string(max_count) +
                " numbers, found " + std::to_string(a->size()));
      return;
    }
    std::vector<double> tmp;
    for (std::size_t i = 0; i < a->size(); ++i) {
      auto v = as_number(*a->get(i));
      if (!v) return wrong_type(key, *n, "an array of numbers");
      if (!check_range(key, *n, *v, range, unit)) return;
      tmp.push_back(*v);
    }
    values = std::move(tmp);
  }

  void table(std::string_view key, const Body& body, std::string_view) override {
    const toml::node* n = find(key);
    static const toml::table kEmpty;
    const toml::table* t = &kEmpty;
    if (n) {
      t = n->as_table();
      if (!t) return wrong_type(key, *n, "a table");
    }
    Reader child(*t, join_key(prefix_, key), ctx_);
    body(child);
    child.report_unknown();
  }

  void table_array(std::string_view key, std::size_t& count, std::size_t max_count,
                   const std::function<void(std::size_t, Section&)>& entry,
                   std::string_view) override {
    const toml::node* n = find(key);
    if (!n) {
      // Absent: the defaults stand, each entry bound against an empty table.
      static const toml::table kEmpty;
      for (std::size_t i = 0; i < count; ++i) {
        Reader child(kEmpty, join_key(prefix_, key) + "[" + std::to_string(i) + "]", ctx_);
        entry(i, child);
      }
      return;
    }
    auto a = n->as_array();
    if (!a || !a->is_array_of_tables()) return wrong_type(key, *n, "an array of tables [[...]]");
    if (a->size() > max_count) {
      issue(key, "",
            "at most " + std::to_string(max_count) + " entries allowed, found " +
                std::to_string(a->size()));
      return;
    }
    count = a->size();
    for (std::size_t i = 0; i < a->size(); ++i) {
      Reader child(*a->get(i)->as_table(), join_key(prefix_, key) + "[" + std::to_string(i) + "]",
                   ctx_);
      entry(i, child);
      child.report_unknown();
    }
  }

  void fail(std::string_view key, std::string_view message) override {
    const toml::node* n = table_.get(key);
    issue(key, n ? describe_node(*n) : "", std::string(message));
  }

  void report_unknown() {
    for (auto&& [k, v] : table_) {
      if (!seen_.count(std::string(k.str()))) {
        issue(k.str(), describe_node(v), "unknown key");
      }
    }
  }

 private:
  const toml::node* find(std::string_view key) {
    seen_.insert(std::string(key));
    return table_.get(key);
  }

  void wrong_type(std::string_view key, const toml::node& n, const std::string& expected) {
    issue(key, describe_node(n), "wrong type: found " + type_name(n) + ", expected " + expected);
  }

  bool check_range(std::string_view key, const toml::node& n, double v, Range range,
                   std::string_view unit) {
    if (!std::isfinite(v) || v < range.min || v > range.max) {
      std::string u = unit.empty() ? "" : " " + std::string(unit);
      issue(key, describe_node(n),
            "out of range: expected a finite value in " + range_text(range) + u);
      return false;
    }
    return true;
  }

  void issue(std::string_view key, std::string value, std::string message) {
    const toml::node* n = table_.get(key);
    if (n && n->source().begin.line > 0) {
      message += " (line " + std::to_string(n->source().begin.line) + ")";
    }
    ctx_.issues.push_back(
        {ctx_.file, join_key(prefix_, key), std::move(value), std::move(message)});
  }

  const toml::table& table_;
  std::string prefix_;
  Context& ctx_;
  std::set<std::string> seen_;
};

void bind_table(const toml::table& root, Context& ctx, const Body& bind) {
  Reader reader(root, "", ctx);
  bind(reader);
  reader.report_unknown();
  if (!ctx.issues.empty()) throw ConfigError(std::move(ctx.issues));
}

// ---- Writer ------------------------------------------------------------------------------------
class Writer final : public Section {
 public:
  explicit Writer(std::string header) : header_(std::move(header)) {}

  void number(std::string_view key, double& value, Range, std::string_view unit,
              std::string_view doc) override {
    line(key, toml_number(value), doc, unit);
  }
  void integer(std::string_view key, std::int64_t& value, IntRange, std::string_view doc) override {
    line(key, std::to_string(value), doc, "");
  }
  void boolean(std::string_view key, bool& value, std::string_view doc) override {
    line(key, value ? "true" : "false", doc, "");
  }
  void string(std::string_view key, std::string& value, std::string_view doc, bool) override {
    line(key, quote(value), doc, "");
  }
  void choice(std::string_view key, std::string& value, std::span<const std::string_view> allowed,
              std::string_view doc) override {
    std::string d(doc);
    d += " (one of:";
    for (auto a : allowed)
      d += " " + std::string(a);
    d += ")";
    line(key, quote(value), d, "");
  }
  void numbers(std::string_view key, std::span<double> values, Range, std::string_view unit,
               std::string_view doc) override {
    std::string s = "[";
    for (std::size_t i = 0; i < values.size(); ++i)
      s += (i ? ", " : "") + toml_number(values[i]);
    line(key, s + "]", doc, unit);
  }
  void number_list(std::string_view key, std::vector<double>& values, std::size_t, std::size_t,
                   Range, std::string_view unit, std::string_view doc) override {
    std::span<double> s(values);
    numbers(key, s, {}, unit, doc);
  }
  void table(std::string_view key, const Body& body, std::string_view doc) override {
    Writer child(join_key(header_, key));
    body(child);
    children_ += "\n# " + std::string(doc) + "\n[" + child.header_ + "]\n" + child.text();
  }
  void table_array(std::string_view key, std::size_t& count, std::size_t,
                   const std::function<void(std::size_t, Section&)>& entry,
                   std::string_view doc) override {
    for (std::size_t i = 0; i < count; ++i) {
      Writer child(join_key(header_, key));
      entry(i, child);
      children_ += "\n# " + std::string(doc) + "\n[[" + child.header_ + "]]\n" + child.text();
    }
  }
  void fail(std::string_view, std::string_view) override {}

  std::string text() const { return body_ + children_; }

 private:
  void line(std::string_view key, const std::string& value, std::string_view doc,
            std::string_view unit) {
    body_ += std::string(key) + " = " + value;
    if (!doc.empty() || !unit.empty()) {
      body_ += "  # " + std::string(doc);
      if (!unit.empty()) body_ += " [" + std::string(unit) + "]";
    }
    body_ += "\n";
  }

  std::string header_;
  std::string body_;
  std::string children_;
};

// ---- Documenter --------------------------------------------------------------------------------
class Documenter final : public Section {
 public:
  explicit Documenter(std::string prefix, std::string doc = {})
      : prefix_(std::move(prefix)), doc_(std::move(doc)) {}

  void number(std::string_view key, double& value, Range range, std::string_view unit,
              std::string_view doc) override {
    row(key, "number", format_number(value), range_text(range), unit, doc);
  }
  void integer(std::string_view key, std::int64_t& value, IntRange range,
               std::string_view doc) override {
    row(key, "integer", std::to_string(value),
        "[" +
            (range.min == std::numeric_limits<std::int64_t>::min() ? std::string("-inf")
                                                                   : std::to_string(range.min)) +
            ", " +
            (range.max == std::numeric_limits<std::int64_t>::max() ? std::string("inf")
                                                                   : std::to_string(range.max)) +
            "]",
        "", doc);
  }
  void boolean(std::string_view key, bool& value, std::string_view doc) override {
    row(key, "boolean", value ? "true" : "false", "", "", doc);
  }
  void string(std::string_view key, std::string& value, std::string_view doc,
              bool is_path) override {
    row(key, is_path ? "path" : "string", value.empty() ? "\"\"" : quote(value), "", "", doc);
  }
  void choice(std::string_view key, std::string& value, std::span<const std::string_view> allowed,
              std::string_view doc) override {
    std::string list;
    for (auto a : allowed)
      list += (list.empty() ? "" : ", ") + std::string("`") + std::string(a) + "`";
    row(key, "choice", quote(value), list, "", doc);
  }
  void numbers(std::string_view key, std::span<double> values, Range range, std::string_view unit,
               std::string_view doc) override {
    std::string s = "[";
    for (std::size_t i = 0; i < values.size(); ++i)
      s += (i ? ", " : "") + format_number(values[i]);
    row(key, std::to_string(values.size()) + " numbers", s + "]", range_text(range), unit, doc);
  }
  void number_list(std::string_view key, std::vector<double>& values, std::size_t min_count,
                   std::size_t max_count, Range range, std::string_view unit,
                   std::string_view doc) override {
    std::string s = "[";
    for (std::size_t i = 0; i < values.size(); ++i)
      s += (i ? ", " : "") + format_number(values[i]);
    row(key, std::to_string(min_count) + "–" + std::to_string(max_count) + " numbers", s + "]",
        range_text(range), unit, doc);
  }
  void table(std::string_view key, const Body& body, std::string_view doc) override {
    Documenter child(join_key(prefix_, key), std::string(doc));
    body(child);
    children_ += child.text("[" + child.prefix_ + "]");
  }
  void table_array(std::string_view key, std::size_t& count, std::size_t max_count,
                   const std::function<void(std::size_t, Section&)>& entry,
                   std::string_view doc) override {
    Documenter child(join_key(prefix_, key),
                     std::string(doc) + " Up to " + std::to_string(max_count) +
                         " entries; the default has " + std::to_string(count) + ".");
    if (count > 0) entry(0, child);
    children_ += child.text("[[" + child.prefix_ + "]]");
  }
  void fail(std::string_view, std::string_view) override {}

  std::string text(const std::string& title) const {
    std::string out;
    if (!rows_.empty() || !title.empty()) {
      out += "\n### `" + title + "`\n\n";
      if (!doc_.empty()) out += doc_ + "\n\n";
      if (!rows_.empty()) {
        out += "| key | type | default | accepted | unit | meaning |\n";
        out += "|---|---|---|---|---|---|\n";
        out += rows_;
      }
    }
    return out + children_;
  }

 private:
  void row(std::string_view key, const std::string& type, const std::string& def,
           const std::string& accepted, std::string_view unit, std::string_view doc) {
    rows_ += "| `" + std::string(key) + "` | " + type + " | `" + def + "` | " + accepted + " | " +
             std::string(unit) + " | " + std::string(doc) + " |\n";
  }

  std::string prefix_;
  std::string doc_;
  std::string rows_;
  std::string children_;
};

}  // namespace

std::string Issue::to_string() const {
  std::string s = file;
  if (!key.empty()) s += ": " + key;  // a whole-file issue (unreadable, bad TOML) has no key
  if (!value.empty()) s += " = " + value;
  return s + ": " + message;
}

static std::string join_issues(const std::vector<Issue>& issues) {
  std::string s;
  for (const auto& i : issues)
    s += (s.empty() ? "" : "\n") + i.to_string();
  return s;
}

ConfigError::ConfigError(std::vector<Issue> issues)
    : std::runtime_error(join_issues(issues)), issues_(std::move(issues)) {}

void load_file(const std::string& file, const Body& bind) {
  Context ctx{file, std::filesystem::path(file).parent_path().string(), {}};
  if (ctx.base_dir.empty()) ctx.base_dir = ".";
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError({{file, "", "", "cannot open the file for reading"}});
  std::stringstream ss;
  ss << in.rdbuf();
  const toml::table root = parse_text(ss.str(), file);
  bind_table(root, ctx, bind);
}

void load_string(std::string_view text, std::string_view name, const Body& bind,
                 const std::string& base_dir) {
  Context ctx{std::string(name), base_dir, {}};
  const toml::table root = parse_text(text, ctx.file);
  bind_table(root, ctx, bind);
}

std::string to_toml(const Body& bind) {
  Writer w("");
  bind(w);
  return w.text();
}

std::string to_markdown(const Body& bind) {
  Documenter d("");
  bind(d);
  return d.text("");
}

}  // namespace imp::config
