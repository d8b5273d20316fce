// A site calibration file to edit in a test: the default site file with literal edits, in a
// per-test folder beside a copy of the default tracking/ folder (the camera and layout files it
// names). Shared by the config tests of its fields and the calibration tests of what it names.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>

#include "kobito/config/data_dir.hpp"

namespace kobito::test_support {

class SiteFile {
 public:
  // Each pair of `edit` replaces the first occurrence of .first.
  explicit SiteFile(std::initializer_list<std::pair<std::string, std::string>> edit = {}) {
    const auto* test = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("kobito_site_" + std::string(test->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    std::filesystem::copy(DefaultDataDir() / "tracking", dir_ / "tracking",
                          std::filesystem::copy_options::recursive |
                              std::filesystem::copy_options::overwrite_existing);
    std::ifstream in(DefaultDataDir() / "site_calibration.toml");
    text_.assign(std::istreambuf_iterator<char>(in), {});
    for (const auto& [from, to] : edit) {
      const size_t at = text_.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) text_.replace(at, from.size(), to);
    }
    std::ofstream(path()) << text_;
  }
  ~SiteFile() { std::filesystem::remove_all(dir_); }
  SiteFile(const SiteFile&) = delete;
  SiteFile& operator=(const SiteFile&) = delete;

  std::filesystem::path path() const { return dir_ / "site.toml"; }
  const std::filesystem::path& dir() const { return dir_; }
  // The line of the file on which `text` first appears (1-based).
  int LineOf(const std::string& text) const {
    return 1 + int(std::count(text_.begin(), text_.begin() + text_.find(text), '\n'));
  }

 private:
  std::filesystem::path dir_;
  std::string text_;
};

}  // namespace kobito::test_support
