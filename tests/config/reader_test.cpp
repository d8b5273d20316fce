// The TOML reader: values, ranges, and errors that name file, line and field.
#include "kobito/config/reader.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

namespace kobito {
namespace {

TEST(Reader, ReadsValuesOfEveryKind) {
  auto doc = ParseToml(R"(
name = "k"
[body]
mass_kg = 0.04
count = 3
on = true
p = [1.0, 2, 3.5]
q = [1.0, 0.0, 0.0, 0.0]
pts = [[0, 0, 0], [1, 0, 0]]
)",
                       "mem.toml");
  ASSERT_TRUE(doc);
  TableReader root = doc->root();
  EXPECT_EQ(root.String("name"), "k");
  TableReader body = root.Table("body");
  EXPECT_DOUBLE_EQ(body.Number("mass_kg", Positive()), 0.04);
  EXPECT_EQ(body.Integer("count"), 3);
  EXPECT_TRUE(body.Bool("on"));
  EXPECT_EQ(body.Vec3("p"), glm::dvec3(1.0, 2.0, 3.5));
  EXPECT_EQ(body.Quat("q"), glm::dquat(1.0, 0.0, 0.0, 0.0));
  EXPECT_EQ(body.Vec3List("pts").size(), 2u);
  EXPECT_FALSE(doc->Finish());
}

TEST(Reader, MissingFieldNamesFileLineAndPath) {
  auto doc = ParseToml("[body]\nheight_m = 1.0\n", "kobito.toml");
  ASSERT_TRUE(doc);
  doc->root().Table("body").Number("mass_kg");
  auto err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_EQ(err->where, "kobito.toml:1: body");
  EXPECT_EQ(err->what, "missing field 'mass_kg'");
}

TEST(Reader, OutOfRangeNamesTheField) {
  auto doc = ParseToml("[body]\n\nmass_kg = -4.0\n", "kobito.toml");
  ASSERT_TRUE(doc);
  doc->root().Table("body").Number("mass_kg", Positive());
  auto err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_EQ(err->message(), "kobito.toml:3: body.mass_kg: must be > 0 (got -4)");
}

TEST(Reader, WrongTypeIsAnError) {
  auto doc = ParseToml("mass_kg = \"heavy\"\n", "w.toml");
  ASSERT_TRUE(doc);
  doc->root().Number("mass_kg");
  auto err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_EQ(err->message(), "w.toml:1: mass_kg: expected a number, found a string");
}

TEST(Reader, UnknownFieldIsReported) {
  auto doc = ParseToml("[body]\nmass_kg = 1.0\nmas_kg = 2.0\n", "k.toml");
  ASSERT_TRUE(doc);
  doc->root().Table("body").Number("mass_kg");
  auto err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_EQ(err->where, "k.toml:3: body.mas_kg");
}

TEST(Reader, NonUnitQuaternionIsRejected) {
  auto doc = ParseToml("q = [1.0, 0.1, 0.0, 0.0]\n", "q.toml");
  ASSERT_TRUE(doc);
  doc->root().Quat("q");
  auto err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_NE(err->what.find("unit norm"), std::string::npos);
}

TEST(Reader, SyntaxErrorNamesLineAndColumn) {
  auto doc = ParseToml("a = 1\nb = = 2\n", "bad.toml");
  ASSERT_FALSE(doc);
  EXPECT_EQ(doc.error().where.rfind("bad.toml:2:", 0), 0u) << doc.error().message();
}

TEST(Reader, MissingFileIsAnError) {
  auto doc = LoadToml("/nonexistent/world.toml");
  ASSERT_FALSE(doc);
  EXPECT_EQ(doc.error().message(), "/nonexistent/world.toml: no such file");
}

TEST(Reader, KeysComeInFileOrder) {
  auto doc = ParseToml("zeta = 1\nalpha = 2\nmid = 3\n", "o.toml");
  ASSERT_TRUE(doc);
  EXPECT_EQ(doc->root().Keys(), (std::vector<std::string>{"zeta", "alpha", "mid"}));
}

}  // namespace
}  // namespace kobito

namespace kobito {
namespace {

// toml++ asserts on some malformed input in debug builds; the reader must still return an error.
TEST(Reader, MalformedTableHeaderIsAnErrorNotACrash) {
  for (const char* text : {"[[}keyframe]]\n", "[}a]\n", "a = [1, }\n", "[[a]]\n[a]\n"}) {
    auto doc = ParseToml(text, "bad.toml");
    EXPECT_FALSE(doc) << text;
  }
}

TEST(Reader, NanIsNotANumberForTheReader) {
  auto doc = ParseToml("q = [nan, 0.0, 0.0, 1.0]\nm = nan\n", "n.toml");
  ASSERT_TRUE(doc);
  doc->root().NumberList("q");
  auto err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_EQ(err->message(), "n.toml:1: q: element 0 is not a finite number");
  auto doc2 = ParseToml("m = nan\n", "n.toml");
  doc2->root().Number("m");
  EXPECT_EQ(doc2->Finish()->message(), "n.toml:1: m: expected a finite number, found nan");
}

}  // namespace
}  // namespace kobito

namespace kobito {
namespace {

// Text in any script, in strings and comments: U+00A1..U+0499 (ü, é, Cyrillic) reached
// undefined behaviour in toml++ 3.3 (found by reader_fuzz) and were refused before.
TEST(Reader, Utf8InStringsAndCommentsIsRead) {
  const std::string names[] = {
      "Museum f\xC3\xBCr Naturkunde",              // ü
      "Caf\xC3\xA9 des \xC2\xA7 \xC2\xB0",         // é, §, °
      "\xD0\x9C\xD1\x83\xD0\xB7\xD0\xB5\xD0\xB9",  // Музей
      "\xE5\xB0\x8F\xE4\xBA\xBA",                  // 小人 (CJK)
      "\xF0\x9F\x8D\xB5 \xF0\x9F\xA7\x9A",         // 🍵 🧚 (beyond the BMP)
      "\xE2\xB3\x80 \xEF\xB0\x80 \xE3\x80\x81",    // U+2CC0, U+FC00, U+3001
  };
  for (const std::string& name : names) {
    const std::string text = "# " + name + "\nname = \"" + name + "\" # " + name +
                             "\nlines = \"\"\"\\\n" + name + "\"\"\"\n";
    auto doc = ParseToml(text, "u.toml");
    ASSERT_TRUE(doc) << doc.error().message();
    EXPECT_EQ(doc->root().String("name"), name);
    EXPECT_EQ(doc->root().String("lines"), name);
    EXPECT_FALSE(doc->Finish());
  }
  auto escaped = ParseToml("unit = \"\\u00B0\"\n", "ok.toml");
  ASSERT_TRUE(escaped);
  EXPECT_EQ(escaped->root().String("unit"), "\xC2\xB0");
}

TEST(Reader, InvalidUtf8AndControlCharactersAreRefusedWithLineAndColumn) {
  const std::pair<std::string, std::string> cases[] = {
      {"a = 1\n# f\xFCr\n", "u.toml:2:4: byte 0xFC is not UTF-8 (save the file as UTF-8)"},
      {"s = \"\xC3\"\n", "u.toml:1:6: byte 0x22 does not continue a UTF-8 character"},
      {"s = \"\xE5\xB0", "u.toml:1:6: the last character is cut off: not UTF-8"},
      {"s = \"\xC0\xAF\"\n", "u.toml:1:6: an invalid UTF-8 sequence (code point U+002F)"},
      {"# \xED\xA0\x80\n", "u.toml:1:3: an invalid UTF-8 sequence (code point U+D800)"},
      {"# \xF4\x90\x80\x80\n", "u.toml:1:3: an invalid UTF-8 sequence (code point U+110000)"},
      {"# \x80\n", "u.toml:1:3: byte 0x80 is not UTF-8 (save the file as UTF-8)"},
      {"s = \"\xC3\xBC\x07\"\n",
       "u.toml:1:7: control character U+0007 (in a string, write it as \\u0007)"},
      {"# \x7F\n", "u.toml:1:3: control character U+007F (in a string, write it as \\u007F)"},
      {"# \xC2\x85\n", "u.toml:1:3: control character U+0085 (in a string, write it as \\u0085)"},
  };
  for (const auto& [text, message] : cases) {
    auto doc = ParseToml(text, "u.toml");
    ASSERT_FALSE(doc) << message;
    EXPECT_EQ(doc.error().message(), message);
  }
}

// A scratch folder with `files` (name, text) in it.
std::filesystem::path Files(const std::vector<std::pair<std::string, std::string>>& files) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kobito_reader_" +
                    std::string(testing::UnitTest::GetInstance()->current_test_info()->name()) +
                    "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "user");
  for (const auto& [name, text] : files) std::ofstream(dir / name) << text;
  return dir;
}

constexpr const char* kDefaults = R"(camera = "camera.toml"
[detector]
family = "tag36h11"
quad_decimate = 2.0
[roi]
margin_px = 20
sizes = [1, 2, 3]
)";

TEST(Reader, OverlayInheritsWhatTheUserFileDoesNotName) {
  const auto dir = Files({{"defaults.toml", kDefaults},
                          {"user/mine.toml",
                           "[detector]\nquad_decimate = 1.5\n[roi]\n"
                           "sizes = [7]\n"}});
  auto doc = LoadTomlOver(dir / "defaults.toml", dir / "user/mine.toml");
  ASSERT_TRUE(doc) << doc.error().message();
  TableReader root = doc->root();
  TableReader det = root.Table("detector");
  EXPECT_EQ(det.String("family"), "tag36h11");  // inherited
  EXPECT_EQ(det.Number("quad_decimate"), 1.5);  // the user's
  TableReader roi = root.Table("roi");
  EXPECT_EQ(roi.Number("margin_px"), 20);                      // a table merged key by key
  EXPECT_EQ(roi.NumberList("sizes"), std::vector<double>{7});  // an array replaced whole
  EXPECT_EQ(root.Path("camera"), dir / "camera.toml");         // relative to the defaults' file
  EXPECT_FALSE(doc->Finish());
  std::filesystem::remove_all(dir);
}

TEST(Reader, OverlayReportsTheUsersTypoAtTheirFileAndLine) {
  const auto dir = Files({{"defaults.toml", kDefaults},
                          {"user/mine.toml",
                           "camera = \"cam.yaml\"\n\n[detector]\n"
                           "quad_decimat = 1.5\n"}});
  auto doc = LoadTomlOver(dir / "defaults.toml", dir / "user/mine.toml");
  ASSERT_TRUE(doc) << doc.error().message();
  TableReader root = doc->root();
  EXPECT_EQ(root.Path("camera"), dir / "user/cam.yaml");  // relative to the user's file
  TableReader det = root.Table("detector");
  det.String("family");
  det.Number("quad_decimate");
  root.Table("roi").Number("margin_px");
  root.Table("roi").NumberList("sizes");
  auto err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_EQ(err->message(), (dir / "user/mine.toml").string() +
                                ":4: detector.quad_decimat: unknown field (misspelt, or not used "
                                "by this version)");
  // A bad value is reported where it was written, too.
  std::ofstream(dir / "user/mine.toml", std::ios::trunc) << "[roi]\nmargin_px = -3\n";
  doc = LoadTomlOver(dir / "defaults.toml", dir / "user/mine.toml");
  ASSERT_TRUE(doc);
  doc->root().Table("roi").Number("margin_px", NonNegative());
  err = doc->Finish();
  ASSERT_TRUE(err);
  EXPECT_EQ(err->message(),
            (dir / "user/mine.toml").string() + ":2: roi.margin_px: must be >= 0 (got -3)");
  std::filesystem::remove_all(dir);
}

TEST(Reader, OverlayTextReloadsToTheSameValuesWithPathsMadeAbsolute) {
  const auto dir =
      Files({{"defaults.toml", kDefaults}, {"user/mine.toml", "[roi]\nmargin_px = 0.015\n"}});
  auto doc = LoadTomlOver(dir / "defaults.toml", dir / "user/mine.toml");
  ASSERT_TRUE(doc);
  EXPECT_EQ(doc->root().Path("camera"), dir / "camera.toml");
  const std::string text = doc->Text();
  EXPECT_NE(text.find("camera = \"" + (dir / "camera.toml").string() + "\""), std::string::npos)
      << text;
  EXPECT_NE(text.find("margin_px = 0.015\n"), std::string::npos) << text;  // not 0.01499999...
  auto again = ParseToml(text, "printed.toml");
  ASSERT_TRUE(again) << again.error().message();
  TableReader root = again->root();
  EXPECT_EQ(root.Path("camera"), dir / "camera.toml");
  EXPECT_EQ(root.Table("detector").String("family"), "tag36h11");
  EXPECT_EQ(root.Table("detector").Number("quad_decimate"), 2.0);
  EXPECT_EQ(root.Table("roi").Number("margin_px"), 0.015);
  EXPECT_EQ(root.Table("roi").NumberList("sizes"), (std::vector<double>{1, 2, 3}));
  EXPECT_FALSE(again->Finish());
  EXPECT_EQ(again->Text(), text);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kobito
