#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "tools/imp/command.hpp"

namespace imp::cli {

std::string source_file(std::string_view relative) {
  const char* root = std::getenv("IMP_SOURCE_DIR");
  return std::string(root != nullptr ? root : IMP_CLI_SOURCE_DIR) + "/" + std::string(relative);
}

double parse_number(std::string_view option, const char* text, double min, double max) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= min) || !(v <= max)) {
    std::ostringstream msg;
    msg << option << ": '" << text << "' is not a number in [" << min << ", " << max << "]";
    throw std::invalid_argument(msg.str());
  }
  return v;
}

ArgReader::ArgReader(int argc, char** argv, std::string command)
    : argc_(argc), argv_(argv), command_(std::move(command)) {}

bool ArgReader::next() {
  if (++i_ >= argc_) return false;
  name_ = argv_[i_];
  has_inline_value_ = false;
  inline_value_.clear();
  if (const auto eq = name_.find('='); name_.rfind("--", 0) == 0 && eq != std::string::npos) {
    inline_value_ = name_.substr(eq + 1);
    name_.erase(eq);
    has_inline_value_ = true;
  }
  return true;
}

bool ArgReader::flag(std::string_view name) const {
  if (name_ != name) return false;
  if (has_inline_value_) fail(name_ + " takes no value");
  return true;
}

std::string ArgReader::value() {
  if (has_inline_value_) return inline_value_;
  if (i_ + 1 >= argc_) fail(name_ + " needs a value");
  return argv_[++i_];
}

double ArgReader::number(double min, double max) {
  const std::string text = value();
  return parse_number(name_, text.c_str(), min, max);
}

std::int64_t ArgReader::integer(std::int64_t min, std::int64_t max) {
  const std::string text = value();
  const double v = parse_number(name_, text.c_str(), static_cast<double>(min),
                                static_cast<double>(max));
  if (v != std::floor(v)) fail(name_ + ": '" + text + "' is not a whole number");
  return static_cast<std::int64_t>(v);
}

void ArgReader::unknown() const { fail("unknown option '" + name_ + "'"); }

void ArgReader::fail(const std::string& what) const {
  throw std::invalid_argument(what + " (" + command_ + " --help lists the options)");
}

}  // namespace imp::cli
