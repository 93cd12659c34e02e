// Subcommands of the `imp` executable. Each lives in its own cmd_<name>.cpp in this folder and
// registers itself with a static Registrar; main.cpp dispatches on the first argument.
#pragma once

#include <cstdint>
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

/// Reads a subcommand's options in order: "--name VALUE" and "--name=VALUE" alike, flags, and
/// -h/--help. Every problem throws std::invalid_argument with a message that names the option
/// and ends with where the options are listed ("(imp sim --help lists the options)").
///
///   ArgReader args(argc, argv, "imp sim");
///   while (args.next()) {
///     if (args.help()) { std::fputs(kHelp, stdout); return 0; }
///     if (args.is("--scenario")) file = args.value();
///     else if (args.is("--seconds")) seconds = args.number(0.0, 3600.0);
///     else if (args.flag("--quiet")) quiet = true;
///     else args.unknown();
///   }
class ArgReader {
 public:
  /// argv[0] is the subcommand's name and is skipped; `command` is how messages name it.
  ArgReader(int argc, char** argv, std::string command);

  /// Moves to the next option; false when none is left.
  bool next();
  /// The current option is -h or --help.
  [[nodiscard]] bool help() const { return name_ == "-h" || name_ == "--help"; }
  /// The current option is `name` (one that takes a value: read it with value() or number()).
  [[nodiscard]] bool is(std::string_view name) const { return name_ == name; }
  /// The current option is the flag `name`. @throws when it was given a value ("--quiet=1").
  [[nodiscard]] bool flag(std::string_view name) const;
  /// The current argument is the first one (where a subcommand takes a word, as `imp eval paper`).
  [[nodiscard]] bool first() const { return i_ == 1; }

  /// The current option's value: after '=' or the next argument. @throws when there is none.
  std::string value();
  /// The value as a number in [min, max].
  double number(double min, double max);
  /// The value as a whole number in [min, max].
  std::int64_t integer(std::int64_t min, std::int64_t max);

  /// @throws the message for an option this command does not know.
  [[noreturn]] void unknown() const;
  /// @throws `what` followed by where the options are listed.
  [[noreturn]] void fail(const std::string& what) const;

 private:
  int argc_;
  char** argv_;
  int i_ = 0;
  std::string command_;
  std::string name_;
  std::string inline_value_;
  bool has_inline_value_ = false;
};

}  // namespace imp::cli
