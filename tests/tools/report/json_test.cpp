// The small JSON value used for results.json and Google Benchmark output.
#include "tools/report/json.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::report {
namespace {

TEST(Json, RoundTripsNestedValuesInOrder) {
  Json j = Json::object();
  j.set("b", 2.5);
  j.set("a", "x\"y\n");
  Json arr = Json::array();
  arr.push(true);
  arr.push(Json());
  arr.push(-1e-7);
  j.set("list", arr);
  const std::string text = j.dump();
  EXPECT_LT(text.find("\"b\""), text.find("\"a\""));
  const Json back = Json::parse(text);
  EXPECT_DOUBLE_EQ(back.find("b")->as_number(), 2.5);
  EXPECT_EQ(back.find("a")->as_string(), "x\"y\n");
  ASSERT_EQ(back.find("list")->as_array().size(), 3u);
  EXPECT_TRUE(back.find("list")->as_array()[0].as_bool());
  EXPECT_TRUE(back.find("list")->as_array()[1].is_null());
  EXPECT_DOUBLE_EQ(back.find("list")->as_array()[2].as_number(), -1e-7);
  EXPECT_EQ(back.dump(-1), j.dump(-1));
}

TEST(Json, NonFiniteNumbersAreWrittenAsNull) {
  Json j = Json::object();
  j.set("nan", std::nan(""));
  EXPECT_EQ(j.dump(-1), "{\"nan\":null}");
}

TEST(Json, ParsesGoogleBenchmarkOutput) {
  const Json j = Json::parse(R"({"context": {"date": "2026", "num_cpus": 2},
    "benchmarks": [{"name": "BM_X/8_median", "run_type": "aggregate", "aggregate_name":
    "median", "real_time": 1.25e+02, "cpu_time": 120, "time_unit": "ns"}]})");
  const auto& b = j.find("benchmarks")->as_array();
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].find("aggregate_name")->as_string(), "median");
  EXPECT_DOUBLE_EQ(b[0].find("real_time")->as_number(), 125.0);
}

TEST(Json, RejectsMalformedTextWithAnOffset) {
  EXPECT_THROW((void)Json::parse("{\"a\": }"), std::runtime_error);
  EXPECT_THROW((void)Json::parse("[1, 2"), std::runtime_error);
  EXPECT_THROW((void)Json::parse("{} x"), std::runtime_error);
  EXPECT_THROW((void)Json::parse("\"abc"), std::runtime_error);
  EXPECT_THROW((void)Json::parse(std::string(1000, '[')), std::runtime_error);
  try {
    (void)Json::parse("[1, ?]");
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("offset 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)Json::parse("1").as_string(), std::runtime_error);
}

}  // namespace
}  // namespace imp::report
