// window.toml: the default loads; bad files give errors naming the file, line and field.
#include "kobito/config/window_def.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <glm/geometric.hpp>

#include "fallback.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito {
namespace {

std::filesystem::path WriteTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::path(testing::TempDir()) / name;
  std::ofstream(path) << text;
  return path;
}

std::string DefaultText() {
  std::ifstream in(DefaultDataDir() / "window.toml");
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(WindowDef, DefaultLoads) {
  auto s = LoadWindowDef(DefaultDataDir() / "window.toml");
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->kobito_colours.size(), 3u);
  EXPECT_NEAR(glm::length(s->light_dir), 1.0, 1e-12);
  EXPECT_EQ(s->size_px, glm::ivec2(1280, 720));
  EXPECT_EQ(s->line_px, 2.0);
  EXPECT_EQ(s->table_axis_m, 0.10);
}

TEST(WindowDef, MissingFileNamesIt) {
  auto s = LoadWindowDef("/nonexistent/window.toml");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("/nonexistent/window.toml"), std::string::npos)
      << s.error().message();
}

TEST(WindowDef, UnknownFieldNamesFileAndField) {
  const auto path = WriteTemp("typo_window.toml",
                              Replace(DefaultText(), "vsync = true", "vsync = true\nvsinc = true"));
  auto s = LoadWindowDef(path);
  ASSERT_FALSE(s);
  const std::string msg = s.error().message();
  EXPECT_NE(msg.find("typo_window.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vsinc"), std::string::npos) << msg;
}

TEST(WindowDef, OutOfRangeValueNamesLineAndField) {
  const auto path =
      WriteTemp("dark_window.toml", Replace(DefaultText(), "darkness = 0.5", "darkness = 1.5"));
  auto s = LoadWindowDef(path);
  ASSERT_FALSE(s);
  const std::string msg = s.error().message();
  EXPECT_NE(msg.find("dark_window.toml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("darkness"), std::string::npos) << msg;
}

TEST(WindowDef, LightBelowTableIsRejected) {
  const auto path = WriteTemp(
      "low_window.toml",
      Replace(DefaultText(), "light_dir = [0.3, 1.0, 0.2]", "light_dir = [0.3, -1.0, 0.2]"));
  auto s = LoadWindowDef(path);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("light_dir"), std::string::npos) << s.error().message();
}

TEST(WindowDef, OverlayColourOutOfRangeNamesTheField) {
  const auto path = WriteTemp(
      "overlay_window.toml",
      Replace(DefaultText(), "tag_colour = [1.0, 0.85, 0.0]", "tag_colour = [1.0, 85, 0.0]"));
  auto s = LoadWindowDef(path);
  ASSERT_FALSE(s);
  const std::string msg = s.error().message();
  EXPECT_NE(msg.find("overlay_window.toml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tag_colour"), std::string::npos) << msg;
  EXPECT_NE(msg.find(">= 0 and <= 1"), std::string::npos) << msg;
}

TEST(WindowDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultWindowFile(), LoadWindowDef);
}

}  // namespace
}  // namespace kobito
