#include "shared/config/config.hpp"

#include <gtest/gtest.h>

namespace imp::config {
namespace {

struct Camera {
  double fx = 615.0;
  std::int64_t width = 640;
  bool enabled = true;
  std::string mode = "depth";
  std::array<double, 3> position{0.1, 0.2, 0.3};
  std::string calibration = "calib.toml";
};

struct Scenario {
  double duration_s = 20.0;
  Camera camera;
  std::size_t actuator_count = 2;
  std::array<std::int64_t, 8> ids{1, 2, 3, 4, 5, 6, 7, 8};
};

void bind(Section& s, Camera& c) {
  s.number("fx", c.fx, {1.0, 5000.0}, "px", "focal length");
  s.integer("width", c.width, {16, 4096}, "image width");
  s.boolean("enabled", c.enabled, "render the camera");
  static constexpr std::array<std::string_view, 2> kModes{"depth", "rgbd"};
  s.choice("mode", c.mode, kModes, "what is rendered");
  s.numbers("position", c.position, {-10, 10}, "m", "camera position");
  s.string("calibration", c.calibration, "calibration file", true);
}

void bind(Section& s, Scenario& sc) {
  s.number("duration", sc.duration_s, {0.0, 3600.0}, "s", "run length");
  s.table(
      "camera", [&](Section& c) { bind(c, sc.camera); }, "the RGB-D camera");
  s.table_array(
      "actuator", sc.actuator_count, 8,
      [&](std::size_t i, Section& a) {
        a.integer("id", sc.ids[i], {0, 127}, "CAN id");
      },
      "one entry per joint");
}

Scenario load(std::string_view text) {
  Scenario sc;
  load_string(
      text, "test.toml", [&](Section& s) { bind(s, sc); }, "/base");
  return sc;
}

std::string error_of(std::string_view text) {
  try {
    load(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, MissingKeysKeepTheDefaults) {
  const Scenario sc = load("");
  EXPECT_EQ(sc.duration_s, 20.0);
  EXPECT_EQ(sc.camera.fx, 615.0);
  EXPECT_EQ(sc.actuator_count, 2u);
}

TEST(Config, ReadsEveryKindOfValue) {
  const Scenario sc = load(R"(
duration = 5
[camera]
fx = 600.5
width = 320
enabled = false
mode = "rgbd"
position = [1, 2.5, -3]
calibration = "sub/c.toml"
[[actuator]]
id = 11
[[actuator]]
id = 12
[[actuator]]
id = 13
)");
  EXPECT_EQ(sc.duration_s, 5.0);  // an integer is accepted for a number
  EXPECT_EQ(sc.camera.fx, 600.5);
  EXPECT_EQ(sc.camera.width, 320);
  EXPECT_FALSE(sc.camera.enabled);
  EXPECT_EQ(sc.camera.mode, "rgbd");
  EXPECT_EQ(sc.camera.position[1], 2.5);
  EXPECT_EQ(sc.camera.calibration, "/base/sub/c.toml");
  ASSERT_EQ(sc.actuator_count, 3u);
  EXPECT_EQ(sc.ids[2], 13);
}

TEST(Config, UnknownKeyIsAnErrorNamingFileKeyAndValue) {
  const std::string e = error_of("[camera]\nfxx = 3\n");
  EXPECT_NE(e.find("test.toml: camera.fxx = 3: unknown key"), std::string::npos) << e;
}

TEST(Config, WrongTypeIsAnError) {
  const std::string e = error_of("[camera]\nfx = \"wide\"\n");
  EXPECT_NE(e.find("camera.fx = \"wide\""), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
}

TEST(Config, OutOfRangeIsAnErrorWithTheRange) {
  const std::string e = error_of("duration = -1\n");
  EXPECT_NE(e.find("duration = -1: out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 3600] s"), std::string::npos) << e;
}

TEST(Config, NonFiniteNumbersAreRejected) {
  EXPECT_NE(error_of("duration = nan\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("duration = inf\n").find("out of range"), std::string::npos);
}

TEST(Config, BadChoiceListsTheAcceptedValues) {
  const std::string e = error_of("[camera]\nmode = \"ir\"\n");
  EXPECT_NE(e.find("\"depth\", \"rgbd\""), std::string::npos) << e;
}

TEST(Config, WrongArrayLengthIsAnError) {
  const std::string e = error_of("[camera]\nposition = [1, 2]\n");
  EXPECT_NE(e.find("expected exactly 3 numbers, found 2"), std::string::npos) << e;
}

TEST(Config, TooManyTableEntriesIsAnError) {
  std::string text;
  for (int i = 0; i < 9; ++i)
    text += "[[actuator]]\nid = 1\n";
  EXPECT_NE(error_of(text).find("at most 8 entries"), std::string::npos);
}

TEST(Config, EveryIssueIsReportedNotOnlyTheFirst) {
  try {
    load("duration = -1\nbogus = 2\n[camera]\nwidth = 1\n");
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.issues().size(), 3u) << e.what();
  }
}

TEST(Config, SyntaxErrorNamesTheLine) {
  const std::string e = error_of("duration = 1\n[camera\n");
  EXPECT_NE(e.find("syntax error at line 2"), std::string::npos) << e;
}

TEST(Config, NonAsciiTextOutsideCommentsIsRejectedWithItsPlace) {
  // U+00E9 between tokens sent toml++ 3.3 into __builtin_unreachable (found by task_config_fuzz).
  const std::string e = error_of("duration = 1\n[camera]\nfx = 3 \xC3\xA9\n");
  EXPECT_NE(e.find("byte 0xC3 at line 3, column 8: non-ASCII text is accepted only in comments"),
            std::string::npos)
      << e;
  // In comments (where to_toml writes π, °, —) it is fine; in strings it is not (toml++ also
  // misbehaved on malformed strings holding such characters).
  EXPECT_EQ(error_of("# \xCF\x80 rad\nduration = 1  # \xC2\xB0\n[camera]\nfx = 3\n"), "");
  EXPECT_NE(error_of("[camera]\nfx = \"\xC3\xA9\"\n").find("accepted only in comments"),
            std::string::npos);
}

TEST(Config, ControlCharactersAreRejectedWithTheirPlace) {
  // TOML allows none; toml++ 3.3 tripped an assertion on one (found by task_config_fuzz).
  static constexpr char kText[] = "duration = 1\n[camera]\nfx = \0\n";
  const std::string e = error_of(std::string(kText, sizeof kText - 1));
  EXPECT_NE(e.find("byte 0x00 at line 3, column 6: control characters are not allowed"),
            std::string::npos)
      << e;
  EXPECT_EQ(error_of("duration = 1\r\n[camera]\r\n\tfx = 3\r\n"), "") << "tab and CR LF are fine";
}

TEST(Config, TableHeadersWithoutAKeyAreRejectedBeforeTheParserSeesThem) {
  // toml++ 3.3 assumes a key follows '[' or '.' in a header (found by task_config_fuzz).
  for (const char* text : {"[#]\n", "[=1]\n", "[[ ,x]]\n", "[camera.]\n", "[camera. #]\n"}) {
    EXPECT_NE(error_of(text).find("expected a key after '[' or '.'"), std::string::npos) << text;
  }
  EXPECT_EQ(error_of("[ camera ]\nfx = 3\n"), "");
  EXPECT_EQ(error_of("[\"camera\"]\nfx = 3\n"), "");
  EXPECT_NE(error_of("[]\n").find("syntax error"), std::string::npos);
}

TEST(Config, ABraceWhereAnArrayElementIsExpectedIsRejectedBeforeTheParserSeesThem) {
  // toml++ 3.3 assumes an array element never starts with '}' (found by task_config_fuzz).
  EXPECT_NE(error_of("[camera]\nfx = [}\n").find(
                "'}' at line 2, column 7: an array is open here, not an inline table"),
            std::string::npos)
      << error_of("[camera]\nfx = [}\n");
  for (const char* text : {"k\t=[[[[[[[[\t}\n", "k = [1,\n  }\n", "k = {a = [1, }\n"}) {
    EXPECT_NE(error_of(text).find("an array is open here"), std::string::npos) << text;
  }
  // Brackets and braces inside strings and comments, nested arrays over several lines and
  // arrays of inline tables are untouched.
  EXPECT_EQ(error_of("[camera]\nfx = 3 # [}\n"), "");
  EXPECT_NE(error_of("[camera]\nfx = \"[}\"\n").find("expected a number"), std::string::npos);
  EXPECT_NE(error_of("[camera]\nfx = [\n  [1, 2],\n  {a = [3]},\n]\n").find("expected a number"),
            std::string::npos);
}

TEST(Config, ABrokenParserAssumptionIsAnErrorInEveryBuild) {
  // toml++ 3.3 assumes that a number-like value does not run into a value terminator; this text
  // breaks that (found by task_config_fuzz). Its checks are kept on in release builds too and a
  // failed one is reported, not assumed.
  const std::string e = error_of("k=66-------- 6,---------l-------0:::::::2");
  EXPECT_NE(e.find("test.toml: malformed TOML: the parser stopped on its internal check"),
            std::string::npos)
      << e;
}

TEST(Config, ValuesInMessagesAreWrittenWithoutTheTomlFormatter) {
  // toml++'s formatter has undefined behaviour for floats below 1; messages print values
  // themselves: small floats, nested arrays, booleans, tables.
  const std::string e = error_of("[camera]\nfx = [0.02, [1e-300, true], {a = 1}]\n");
  EXPECT_NE(e.find("camera.fx = [0.02, [1e-300, true], {...}]"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
}

TEST(Config, MissingFileIsAClearError) {
  try {
    load_file("/nonexistent/x.toml", [](Section&) {});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.toml: cannot open the file for reading"), std::string::npos)
        << e.what();
  }
}

TEST(Config, WrittenTomlReadsBackToTheSameValues) {
  Scenario a;
  a.duration_s = 7.25;
  a.camera.fx = 123.0;
  a.camera.mode = "rgbd";
  a.actuator_count = 3;
  a.ids[2] = 99;
  const std::string text = to_toml([&](Section& s) { bind(s, a); });
  const Scenario b = load(text);
  EXPECT_EQ(b.duration_s, 7.25);
  EXPECT_EQ(b.camera.fx, 123.0);
  EXPECT_EQ(b.camera.mode, "rgbd");
  EXPECT_EQ(b.actuator_count, 3u);
  EXPECT_EQ(b.ids[2], 99);
}

TEST(Config, MarkdownListsEveryKeyWithItsDefault) {
  Scenario sc;
  const std::string md = to_markdown([&](Section& s) { bind(s, sc); });
  EXPECT_NE(md.find("| `fx` | number | `615` | [1, 5000] | px | focal length |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("### `[camera]`"), std::string::npos) << md;
  EXPECT_NE(md.find("### `[[actuator]]`"), std::string::npos) << md;
}

}  // namespace
}  // namespace imp::config
