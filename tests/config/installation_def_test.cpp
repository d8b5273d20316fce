// installation.toml as config/ reads it: a user's file inherits what it leaves out, its paths
// resolved against the file they are written in. (tests/runtime/installation_test.cpp: the
// installation the commands load from it.)
#include "kobito/config/installation_def.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <tuple>

#include "fallback.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito {
namespace {

TEST(InstallationDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  // The data files resolve against the user's data.folder: compared apart.
  test_support::ExpectEveryKeyFallsBackToTheDefault(
      DefaultInstallationFile(), LoadInstallationDef, [](const InstallationDef& d) {
        return std::tuple(d.camera.device, d.camera.size_px, d.camera.fps, d.log.file,
                          d.log.max_file_bytes, d.log.keep_files, d.log.level,
                          d.log.timing_every_s);
      });
}

TEST(InstallationDef, AUsersFileWithoutADataFolderUsesTheDefaultData) {
  const auto dir = std::filesystem::temp_directory_path() / "kobito_installation_def_user";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "installation.toml", std::ios::trunc)
      << "[data]\nworld = \"my_world.toml\"\n";
  auto def = LoadInstallationDef(dir / "installation.toml");
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_TRUE(std::filesystem::equivalent(def->data.folder, DefaultDataDir())) << def->data.folder;
  EXPECT_EQ(def->data.world.filename(), "my_world.toml");
  EXPECT_TRUE(std::filesystem::equivalent(def->data.kobito, DefaultDataDir() / "kobito.toml"));
  EXPECT_EQ(def->camera.device, "/dev/video0");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kobito
