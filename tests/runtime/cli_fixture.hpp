// What the command-line tests of the `kobito` program share: a scratch path, a copy of the default
// data folder to break, an in-place text edit, and the committed demo tag track.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "kobito/config/data_dir.hpp"

namespace kobito::test_support {

inline std::filesystem::path Temp(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / "kobito_cli_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

// A copy of the default data folder (installation.toml and everything it names) to break.
inline std::filesystem::path CopyOfData(const std::string& name) {
  const auto dir = Temp(name);
  std::filesystem::remove_all(dir);
  std::filesystem::copy(DefaultDataDir(), dir, std::filesystem::copy_options::recursive);
  return dir;
}

inline void Edit(const std::filesystem::path& file, const std::string& from,
                 const std::string& to) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  std::ofstream(file) << text;
}

inline const std::string kTrack = std::string(KOBITO_TEST_DATA_DIR) + "/replay/demo_10s.ktt";

}  // namespace kobito::test_support
