// The option reader of the imp subcommands (tools/imp/command.hpp): both value spellings,
// flags, help, numbers with ranges, and the messages of every kind of bad input.
#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tools/imp/command.hpp"

namespace imp::cli {
namespace {

/// argv for ArgReader: argv[0] is the subcommand's name.
class Argv {
 public:
  Argv(std::initializer_list<const char*> args) : storage_(args.begin(), args.end()) {
    storage_.insert(storage_.begin(), "sub");
    for (std::string& s : storage_)
      pointers_.push_back(s.data());
  }
  Argv(const Argv&) = delete;
  Argv& operator=(const Argv&) = delete;
  int argc() { return static_cast<int>(pointers_.size()); }
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> storage_;
  std::vector<char*> pointers_;
};

struct Parsed {
  std::string file;
  double seconds = -1.0;
  std::int64_t count = -1;
  bool quiet = false;
  bool help = false;
};

Parsed parse(Argv&& a) {
  Parsed p;
  ArgReader args(a.argc(), a.argv(), "imp sub");
  while (args.next()) {
    if (args.help()) {
      p.help = true;
    } else if (args.is("--file")) {
      p.file = args.value();
    } else if (args.is("--seconds")) {
      p.seconds = args.number(0.0, 60.0);
    } else if (args.is("--count")) {
      p.count = args.integer(1, 10);
    } else if (args.flag("--quiet")) {
      p.quiet = true;
    } else {
      args.unknown();
    }
  }
  return p;
}

std::string error_of(Argv&& a) {
  try {
    parse(std::move(a));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ArgReader, ReadsValuesAfterASpaceOrAnEqualsSign) {
  const Parsed p = parse({"--file", "a.toml", "--seconds=2.5", "--count", "3", "--quiet"});
  EXPECT_EQ(p.file, "a.toml");
  EXPECT_EQ(p.seconds, 2.5);
  EXPECT_EQ(p.count, 3);
  EXPECT_TRUE(p.quiet);
  EXPECT_FALSE(p.help);
  // A value may itself start with dashes or hold '=' when it follows a space.
  EXPECT_EQ(parse({"--file", "--x=y"}).file, "--x=y");
  EXPECT_EQ(parse({"--file=a=b"}).file, "a=b");
}

TEST(ArgReader, RecognisesHelpInBothSpellings) {
  EXPECT_TRUE(parse({"-h"}).help);
  EXPECT_TRUE(parse({"--quiet", "--help"}).help);
}

TEST(ArgReader, NamesTheOptionAndWhereTheOptionsAreListedInEveryError) {
  const std::string suffix = " (imp sub --help lists the options)";
  EXPECT_EQ(error_of({"--frobnicate"}), "unknown option '--frobnicate'" + suffix);
  EXPECT_EQ(error_of({"--file"}), "--file needs a value" + suffix);
  EXPECT_EQ(error_of({"--quiet=1"}), "--quiet takes no value" + suffix);
  EXPECT_NE(error_of({"--seconds", "abc"}).find("--seconds: 'abc' is not a number in [0, 60]"),
            std::string::npos);
  EXPECT_NE(error_of({"--seconds=61"}).find("is not a number in [0, 60]"), std::string::npos);
  EXPECT_NE(error_of({"--seconds", "nan"}).find("is not a number"), std::string::npos);
  EXPECT_NE(error_of({"--seconds="}).find("--seconds: '' is not a number"), std::string::npos);
  EXPECT_EQ(error_of({"--count", "2.5"}), "--count: '2.5' is not a whole number" + suffix);
  EXPECT_NE(error_of({"--count", "11"}).find("is not a number in [1, 10]"), std::string::npos);
  // A positional word is an unknown option unless the command asks for it.
  EXPECT_EQ(error_of({"paper"}), "unknown option 'paper'" + suffix);
}

TEST(ArgReader, KnowsTheFirstArgumentForASubcommandWord) {
  Argv a{"paper", "paper"};
  ArgReader args(a.argc(), a.argv(), "imp sub");
  ASSERT_TRUE(args.next());
  EXPECT_TRUE(args.first());
  EXPECT_TRUE(args.is("paper"));
  ASSERT_TRUE(args.next());
  EXPECT_FALSE(args.first());
  EXPECT_FALSE(args.next());
}

}  // namespace
}  // namespace imp::cli
