// Replacing one table of a user's TOML file (a site file's [display]) by parsing it: what only
// looks like a header (a line of a multi-line string or array) is kept as text, every other key,
// comment and line end stays as written, and whatever defines the table goes with it.
#include "kobito/config/toml_edit.hpp"

#include <gtest/gtest.h>

#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

constexpr std::string_view kNewDisplay = "[display]\n# new\nmonitor = 1\n";

std::string Replaced(std::string_view text, std::string_view table = kNewDisplay) {
  auto out = ReplaceTomlTable(text, "site.toml", "display", table);
  EXPECT_TRUE(out) << out.error().message();
  return out ? *out : std::string();
}

TEST(ReplaceTomlTable, AHeaderInsideAMultiLineStringIsText) {
  const std::string head =
      "site = \"Museum für Kobito\"  # ü, in UTF-8\n"
      "notes = \"\"\"\n"
      "[display]\n"
      "monitor = 9\n"
      "\"\"\"\n"
      "\n"
      "# the camera\n"
      "[camera]\n"
      "card = \"cam\"\n"
      "\n"
      "# above the display\n";
  const std::string tail =
      "# the actuator\n"
      "[actuator]\n"
      "p = [1.0, 2.0, 3.0]\n";
  const std::string out =
      Replaced(head + "[display]\n# old comment\nmonitor = 0\nmapping = \"fit\"\n\n" + tail);
  EXPECT_EQ(out, head + std::string(kNewDisplay) + "\n" + tail);
  auto doc = ParseToml(out, "site.toml");
  ASSERT_TRUE(doc) << doc.error().message();
  TableReader root = doc->root();
  EXPECT_EQ(root.String("site"), "Museum für Kobito");
  EXPECT_EQ(root.String("notes"), "[display]\nmonitor = 9\n");
  EXPECT_EQ(root.Table("camera").String("card"), "cam");
  EXPECT_EQ(root.Table("actuator").NumberList("p"), (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(root.Table("display").Integer("monitor"), 1);
  EXPECT_EQ(root.Table("display").Keys(), std::vector<std::string>{"monitor"});
  EXPECT_FALSE(doc->Finish()) << doc->Finish()->message();
}

TEST(ReplaceTomlTable, SubtablesAndArraysOfTablesGoWithTheTable) {
  EXPECT_EQ(Replaced("[display]\nmonitor = 0\n\n[display.sub]\na = 1\n\n[camera]\ncard = \"cam\"\n"
                     "\n[[display.list]]\nb = 2\n\n[[display.list]]\nb = 3\n\n[[other]]\nc = 3\n",
                     "[display]\nmonitor = 1\n"),
            "[display]\nmonitor = 1\n\n[camera]\ncard = \"cam\"\n\n[[other]]\nc = 3\n");
  // Opened by a subtable only, [display] itself never written.
  EXPECT_EQ(Replaced("a = 1\n[display.sub]\nx = 1\n[b]\n", "[display]\nmonitor = 1\n"),
            "a = 1\n[display]\nmonitor = 1\n\n[b]\n");
}

TEST(ReplaceTomlTable, DottedKeysAndInlineTablesAtTheRootGoAndTheTableComesLast) {
  EXPECT_EQ(Replaced("version = 1\ndisplay.monitor = 2 # the second screen\ndisplay.sub.x = 1\n"
                     "[camera]\ncard = \"cam\"\n\n\n",
                     "[display]\nmonitor = 1\n"),
            "version = 1\n[camera]\ncard = \"cam\"\n\n[display]\nmonitor = 1\n");
  // A line of a multi-line array that starts with '[' is no header either.
  EXPECT_EQ(Replaced("points = [\n[1, 2],\n]\ndisplay = { monitor = 2, fullscreen = false }\n",
                     "[display]\nmonitor = 1\n"),
            "points = [\n[1, 2],\n]\n\n[display]\nmonitor = 1\n");
  // Dotted keys at the root and a subtable of the table they opened.
  EXPECT_EQ(Replaced("display.monitor = 2\n[display.sub]\nx = 1\n", "[display]\nmonitor = 1\n"),
            "[display]\nmonitor = 1\n");
}

TEST(ReplaceTomlTable, ACommentLineInsideAStringIsNotTheNextTablesComment) {
  EXPECT_EQ(Replaced("[display]\nnote = \"\"\"\n# looks like a comment\"\"\"\n# the camera\n"
                     "[camera]\ncard = 1\n",
                     "[display]\nmonitor = 1\n"),
            "[display]\nmonitor = 1\n\n# the camera\n[camera]\ncard = 1\n");
}

TEST(ReplaceTomlTable, KeepsCrlfLineEndsTheBomAndUtf8) {
  EXPECT_EQ(Replaced("\xEF\xBB\xBFsite = \"Museum für Kobito\"\r\n\r\n[display]\r\nmonitor = "
                     "0\r\n\r\n# Größe\r\n[camera]\r\ncard = \"cam\"\r\n",
                     "[display]\nmonitor = 1\n"),
            "\xEF\xBB\xBFsite = \"Museum für Kobito\"\r\n\r\n[display]\r\nmonitor = 1\r\n\r\n"
            "# Größe\r\n[camera]\r\ncard = \"cam\"\r\n");
}

TEST(ReplaceTomlTable, AFileWithoutAFinalLineEnd) {
  EXPECT_EQ(
      Replaced("[camera]\ncard = \"cam\"\n[display]\nmonitor = 0", "[display]\nmonitor = 1\n"),
      "[camera]\ncard = \"cam\"\n[display]\nmonitor = 1\n");
  EXPECT_EQ(Replaced("a = 1", "[display]\nmonitor = 1\n"), "a = 1\n\n[display]\nmonitor = 1\n");
  EXPECT_EQ(Replaced("", "[display]\nmonitor = 1\n"), "[display]\nmonitor = 1\n");
}

TEST(ReplaceTomlTable, InvalidTomlIsRefusedByLineAndColumn) {
  auto bad = ReplaceTomlTable("[display]\nmonitor = \n", "site.toml", "display", kNewDisplay);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().where.rfind("site.toml:2:", 0), 0u) << bad.error().message();
  EXPECT_NE(bad.error().what.find("TOML syntax error"), std::string::npos) << bad.error().what;

  auto broken = ReplaceTomlTable("a = 1\n", "site.toml", "display", "[display]\nmonitor = = 1\n");
  ASSERT_FALSE(broken);
  EXPECT_EQ(
      broken.error().message().rfind(
          "site.toml: cannot save [display]: the file would not be valid TOML (site.toml:4:", 0),
      0u)
      << broken.error().message();
}

}  // namespace
}  // namespace kobito
