// A default data file with one regex replacement applied, written where a test may read it.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "kobito/config/data_dir.hpp"

namespace kobito::test_support {

// config/default/`file` with the first match of `pattern` replaced by `repl`, as a file of the
// same name in a folder of the running test (ctest runs tests in parallel processes).
inline std::filesystem::path EditedDefault(const std::filesystem::path& file,
                                           const std::string& pattern, const std::string& repl) {
  std::ifstream in(DefaultDataDir() / file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string edited =
      std::regex_replace(text, std::regex(pattern), repl, std::regex_constants::format_first_only);
  EXPECT_NE(edited, text) << "pattern " << pattern << " not found in " << file;
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const auto dir = std::filesystem::temp_directory_path() / ("kobito_edited_" + test);
  std::filesystem::create_directories(dir);
  const auto out = dir / file.filename();
  std::ofstream(out, std::ios::trunc) << edited;
  return out;
}

}  // namespace kobito::test_support
