#include <cstdlib>
#include <sstream>
#include <stdexcept>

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

}  // namespace imp::cli
