// The installation config: the embedded default loads and names every data file; a bad field is
// an error with file:line: field; paths resolve against the file's folder.
#include "kobito/runtime/installation.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/installation_def.hpp"
#include "temp_dir.hpp"

namespace kobito {
namespace {

using test_support::FreshDir;

std::string DefaultText() {
  std::ifstream in(DefaultInstallationFile());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::filesystem::path WriteEdited(const std::string& from, const std::string& to) {
  const auto file = FreshDir("config") / "installation.toml";
  const std::string text = DefaultText();
  EXPECT_NE(text.find(from), std::string::npos) << from;
  std::ofstream(file) << std::regex_replace(text, std::regex(from), to);
  return file;
}

TEST(Installation, DefaultLoadsWithEveryDataFileAndTheCamera) {
  auto def = LoadInstallationDef(DefaultInstallationFile());
  ASSERT_TRUE(def) << def.error().message();
  for (const auto* file :
       {&def->data.world, &def->data.kobito, &def->data.animation, &def->data.scenarios,
        &def->data.tracking, &def->data.synthetic, &def->data.window})
    EXPECT_TRUE(std::filesystem::is_regular_file(*file)) << file->string();
  EXPECT_EQ(def->camera.device, "/dev/video0");
  EXPECT_EQ(def->camera.size_px, glm::ivec2(1280, 720));
  EXPECT_EQ(def->log.file.filename(), "kobito.log");
  EXPECT_EQ(def->log.max_file_bytes, 10'000'000);
  EXPECT_EQ(def->log.keep_files, 5);
  EXPECT_EQ(def->log.level, LogLevel::kInfo);
  EXPECT_FALSE(def->calibration_file);

  auto inst = runtime::LoadInstallation({});  // the embedded default, as the commands load it
  ASSERT_TRUE(inst) << inst.error().message();
  EXPECT_EQ(inst->tracking.camera.width_px, def->camera.size_px.x);
  EXPECT_EQ(inst->sim.scenarios.Find("demo").has_value(), true);
}

TEST(Installation, BadFieldNamesFileLineAndField) {
  auto def = LoadInstallationDef(WriteEdited("keep_files = 5", "keep_files = -3"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(
      std::regex_search(def.error().message(),
                        std::regex(R"(installation\.toml:\d+: log\.keep_files: must be >= 0)")))
      << def.error().message();
}

TEST(Installation, UnknownFieldIsAnError) {
  auto def = LoadInstallationDef(WriteEdited("fps = 30.0", "fps = 30.0\nexposure = 3"));
  ASSERT_FALSE(def);
  EXPECT_NE(def.error().message().find("camera.exposure"), std::string::npos)
      << def.error().message();
}

TEST(Installation, MissingFileIsNamed) {
  auto def = LoadInstallationDef("/nonexistent/installation.toml");
  ASSERT_FALSE(def);
  EXPECT_NE(def.error().message().find("/nonexistent/installation.toml"), std::string::npos)
      << def.error().message();
}

TEST(Installation, PathsResolveAgainstTheFileAndHome) {
  const auto file = WriteEdited("folder = \"~/.local/state/kobito\"", "folder = \"logs\"");
  auto def = LoadInstallationDef(file);
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->log.file, file.parent_path() / "logs" / "kobito.log");
  EXPECT_EQ(def->data.world, file.parent_path() / "." / "world.toml");

  auto home = LoadInstallationDef(DefaultInstallationFile());
  ASSERT_TRUE(home);
  EXPECT_EQ(home->log.file,
            std::filesystem::path(std::getenv("HOME")) / ".local/state/kobito/kobito.log");
}

TEST(Installation, CalibrationFileIsOptionalAndResolved) {
  auto def = LoadInstallationDef(
      WriteEdited("# file = \"site_calibration.toml\"", "file = \"site_calibration.toml\""));
  ASSERT_TRUE(def) << def.error().message();
  ASSERT_TRUE(def->calibration_file);
  EXPECT_EQ(def->calibration_file->filename(), "site_calibration.toml");
  EXPECT_TRUE(def->calibration_file->is_absolute());
}

}  // namespace
}  // namespace kobito
