// A fresh folder per test and process (ctest runs tests in parallel).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace kobito::test_support {

inline std::filesystem::path FreshDir(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("kobito_" + std::string(test->test_suite_name()) + "_" + test->name() + "_" + name +
              "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace kobito::test_support
