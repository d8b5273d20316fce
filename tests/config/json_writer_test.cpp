// The JSON writer every output goes through: its three layouts byte for byte, numbers as fmt prints
// them, names escaped (nlohmann parses the result back to the same text), non-finite numbers and
// text that is not UTF-8 refused with the field's path.
#include "kobito/config/json_writer.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace kobito::json {
namespace {

const Json kDoc = {{"format", "x"},
                   {"n", 3},
                   {"big", std::uint64_t{1} << 63},
                   {"t", 0.016666666666666666},
                   {"ok", true},
                   {"p", {0.0, -0.5, 1e308}},
                   {"empty", Json::array()},
                   {"none", Json::object()},
                   {"sub", {{"a", nullptr}}}};

TEST(JsonWriter, CompactSpacedAndPrettyLayouts) {
  EXPECT_EQ(Write(kDoc, {}).value(),
            R"({"format":"x","n":3,"big":9223372036854775808,"t":0.016666666666666666,)"
            R"("ok":true,"p":[0,-0.5,1e+308],"empty":[],"none":{},"sub":{"a":null}})");
  EXPECT_EQ(Write(kDoc, {.layout = Layout::kSpaced}).value(),
            R"({"format": "x", "n": 3, "big": 9223372036854775808, "t": 0.016666666666666666, )"
            R"("ok": true, "p": [0, -0.5, 1e+308], "empty": [], "none": {}, "sub": {"a": null}})");
  // As nlohmann's dump(2), numbers apart: 0 where it writes 0.0.
  EXPECT_EQ(
      Write({{"a", {1, 2}}, {"b", {{"c", "d"}}}, {"e", Json::array()}}, {.layout = Layout::kPretty})
          .value(),
      "{\n  \"a\": [\n    1,\n    2\n  ],\n  \"b\": {\n    \"c\": \"d\"\n  },\n  \"e\": []\n}");
}

TEST(JsonWriter, NumbersAreWhatFmtPrints) {
  for (const double x : {0.0, -0.0, 1.0, 0.1, 1.0 / 3, 123456.789, 1e-7, 1e21, 5e-324, -2.5}) {
    EXPECT_EQ(Write(Json(x), {}).value(), fmt::format("{}", x));
    EXPECT_EQ(Write(Json(x), {.decimals = 6}).value(), fmt::format("{:.6f}", x));
    EXPECT_EQ(Json::parse(Write(Json(x), {}).value()).get<double>(), x) << "round trip";
  }
  EXPECT_EQ(Write(Json(-7), {.decimals = 6}).value(), "-7") << "integers stay integers";
  EXPECT_EQ(Write(Json(Rounded(9.96666, 3)), {}).value(), "9.967");
}

TEST(JsonWriter, NamesWithQuotesBackslashesControlsAndUnicodeAreEscaped) {
  for (const std::string name :
       {"we\"ird\\name", "tab\there", "line\nbreak", "bell\x07", "Museum f\xC3\xBCr Kunst",
        "\xE5\xB0\x8F\xE4\xBA\xBA \xF0\x9F\x8D\xB5", "{\"injected\": 1}"}) {
    const auto text = Write({{"scenario", name}, {name, 1}}, {});
    ASSERT_TRUE(text) << name;
    const Json back = Json::parse(*text);
    EXPECT_EQ(back["scenario"], name);
    EXPECT_EQ(back[name], 1);
  }
  EXPECT_EQ(Write({{"s", "we\"ird\\name"}}, {}).value(), R"({"s":"we\"ird\\name"})");
  EXPECT_EQ(Write({{"s", "f\xC3\xBCr"}}, {}).value(), "{\"s\":\"f\xC3\xBCr\"}") << "UTF-8 as is";
}

TEST(JsonWriter, NonFiniteNumbersAreRefusedWithTheirPath) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Json doc = {{"t", 1.0}, {"kobitos", {{{"id", 0}, {"q", {1.0, 0.0, 0.0, 0.0}}}}}};
  doc["kobitos"][0]["q"][2] = nan;
  for (const Style& style : {Style{}, Style{.layout = Layout::kPretty, .decimals = 3}}) {
    const auto text = Write(doc, style);
    ASSERT_FALSE(text);
    EXPECT_EQ(text.error().message(), "kobitos[0].q[2]: not a finite number (nan)");
  }
  EXPECT_EQ(Write({{"x", -inf}}, {}).error().message(), "x: not a finite number (-inf)");
  EXPECT_EQ(Write(Json(inf), {}).error().message(), "the document: not a finite number (inf)");
}

TEST(JsonWriter, TextThatIsNotUtf8IsRefused) {
  const auto text = Write({{"cans", {{{"name", "ok"}}, {{"name", "bad \xFF"}}}}}, {});
  ASSERT_FALSE(text);
  EXPECT_EQ(text.error().message(), "cans[1].name: not valid UTF-8 text");
}

}  // namespace
}  // namespace kobito::json
