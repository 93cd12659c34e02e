// imp — the project's command line: simulator, host pipeline, evaluation, benchmarks.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "tools/imp/command.hpp"

namespace imp::cli {
namespace {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

void print_help() {
  std::printf(
      "imp — interactive mesh planning for robots working on deforming surfaces\n\n"
      "usage: imp <command> [options]     (imp <command> --help for a command's options)\n\n"
      "commands:\n");
  auto commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  for (const auto& c : commands) {
    std::printf("  %-10.*s %.*s\n", static_cast<int>(c.name.size()), c.name.data(),
                static_cast<int>(c.summary.size()), c.summary.data());
  }
}

}  // namespace

void register_command(const Command& command) { registry().push_back(command); }

}  // namespace imp::cli

int main(int argc, char** argv) {
  using imp::cli::registry;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    imp::cli::print_help();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : registry()) {
    if (c.name == argv[1]) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "imp %s: error: %s\n", argv[1], e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "imp: unknown command '%s' (imp --help lists the commands)\n", argv[1]);
  return 2;
}
