// Subcommands of the `imp` executable. Each lives in its own cmd_<name>.cpp in this folder and
// registers itself with a static Registrar; main.cpp dispatches on the first argument.
#pragma once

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

}  // namespace imp::cli
