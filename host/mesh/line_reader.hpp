// Internal: reads a text mesh file line by line and token by token, so that every parse error
// names the file and the line (host/mesh loaders only).
#pragma once

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "host/mesh/tet_mesh.hpp"

namespace imp::host::detail {

/// The largest node, element or entity count a mesh file may declare.
inline constexpr long long kMaxMeshFileCount = 100'000'000;

class LineReader {
 public:
  /// `comment`: character that starts a comment running to the end of the line (0: none).
  /// `skip_blank`: whether empty (or comment-only) lines are skipped.
  LineReader(std::string_view text, std::string name, char comment, bool skip_blank)
      : text_(text), name_(std::move(name)), comment_(comment), skip_blank_(skip_blank) {}

  /// Advances to the next line; false at the end of the text.
  bool next() {
    while (pos_ <= text_.size()) {
      if (pos_ == text_.size()) {
        pos_ = text_.size() + 1;
        return false;
      }
      const std::size_t end = text_.find('\n', pos_);
      const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
      std::string_view line = text_.substr(pos_, stop - pos_);
      pos_ = stop + 1;
      ++line_number_;
      if (comment_ != 0) {
        const std::size_t c = line.find(comment_);
        if (c != std::string_view::npos) line = line.substr(0, c);
      }
      tokens_.clear();
      split(line);
      if (skip_blank_ && tokens_.empty()) continue;
      token_ = 0;
      return true;
    }
    return false;
  }

  /// Next line or an error naming `what` was expected.
  void require_line(std::string_view what) {
    if (!next()) fail("unexpected end of file, expected " + std::string(what));
  }

  [[nodiscard]] std::size_t token_count() const { return tokens_.size(); }
  [[nodiscard]] std::size_t tokens_left() const { return tokens_.size() - token_; }
  [[nodiscard]] std::string_view line_text() const {
    return tokens_.empty() ? std::string_view() : tokens_.front();
  }
  [[nodiscard]] int line() const { return line_number_; }
  [[nodiscard]] const std::string& name() const { return name_; }

  /// The whole (trimmed) line as one string, for section markers like "$Nodes".
  [[nodiscard]] std::string joined() const {
    std::string s;
    for (std::size_t i = 0; i < tokens_.size(); ++i) {
      if (i) s += ' ';
      s += tokens_[i];
    }
    return s;
  }

  std::string_view token(std::string_view what) {
    if (token_ >= tokens_.size()) fail("missing " + std::string(what));
    return tokens_[token_++];
  }

  long long integer(std::string_view what) {
    const std::string_view t = token(what);
    long long v = 0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) {
      fail("expected an integer for " + std::string(what) + ", found '" + std::string(t) + "'");
    }
    return v;
  }

  long long count(std::string_view what, long long max) {
    const long long v = integer(what);
    if (v < 0 || v > max) {
      fail(std::string(what) + " " + std::to_string(v) + " is out of range [0, " +
           std::to_string(max) + "]");
    }
    return v;
  }

  double real(std::string_view what) {
    const std::string_view t = token(what);
    double v = 0.0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v)) {
      fail("expected a finite number for " + std::string(what) + ", found '" + std::string(t) +
           "'");
    }
    return v;
  }

  /// Fails if tokens remain on the line.
  void end_of_line(std::string_view what) {
    if (token_ < tokens_.size()) {
      fail("unexpected extra value '" + std::string(tokens_[token_]) + "' after " +
           std::string(what));
    }
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw MeshFileError(name_, line_number_, message);
  }

 private:
  void split(std::string_view line) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_space(line[i]))
        ++i;
      std::size_t j = i;
      while (j < line.size() && !is_space(line[j]))
        ++j;
      if (j > i) tokens_.push_back(line.substr(i, j - i));
      i = j;
    }
  }
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

  std::string_view text_;
  std::string name_;
  char comment_;
  bool skip_blank_;
  std::size_t pos_ = 0;
  int line_number_ = 0;
  std::vector<std::string_view> tokens_;
  std::size_t token_ = 0;
};

/// Reads a whole file; throws MeshFileError(file, 0, ...) if it cannot be read.
std::string read_text_file(const std::string& path);

/// Throws MeshFileError at `line` of `file` if tet `i` of `mesh` is malformed.
void check_tet_at(const TetMesh& mesh, std::size_t i, const std::string& file, int line);

}  // namespace imp::host::detail
