// Subcommands of the `imp` executable. Each lives in its own cmd_<name>.cpp in this folder and
// registers itself with a static Registrar; main.cpp dispatches on the first argument.
#pragma once

#include <string>
#include <string_view>

namespace imp::cli {

struct Command {
  std::string_view name;     ///< e.g. "sim"
  std::string_view summary;  ///< one line for `imp --help`
  /// argv[0] is the subcommand name; returns the process exit code. May throw: main() prints
  /// the message and exits with status 1.
  int (*run)(int argc, char** argv);
};

void register_command(const Command& command);

struct Registrar {
  explicit Registrar(const Command& command) { register_command(command); }
};

/// A file of the source tree: $IMP_SOURCE_DIR/<relative> when set, else the tree imp was built
/// from (scenarios, task and pipeline defaults that commands load by default).
[[nodiscard]] std::string source_file(std::string_view relative);

/// The value of a numeric option, which must lie in [min, max]. @throws std::invalid_argument
/// naming the option and the text.
[[nodiscard]] double parse_number(std::string_view option, const char* text, double min,
                                  double max);

}  // namespace imp::cli
