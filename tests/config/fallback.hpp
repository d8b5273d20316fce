// Settings files are read over their embedded default (LoadTomlOver): a key a user's file leaves
// out takes the default file's value, never a C++ initialiser's (the defs' fields are zero).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "toml.hpp"  // config/src: toml++ as the reader uses it

namespace kobito::test_support {

// The dotted paths of the leaves of `t` (an array is one leaf).
inline void Leaves(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (auto&& [k, v] : t) {
    const std::string path =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table())
      Leaves(*sub, path, out);
    else
      out.push_back(path);
  }
}

// `root` without the leaf at the dotted `path`, as TOML text.
inline std::string Without(toml::table root, const std::string& path) {
  toml::table* t = &root;
  std::string rest = path;
  for (size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1))
    t = t->get(rest.substr(0, dot))->as_table();
  t->erase(rest);
  std::ostringstream out;
  out << root << '\n';
  return out.str();
}

// For every leaf of `default_file`: a user's file that is the default without it loads, and
// `project` of what it loads equals `project` of the default's; so does an empty user's file.
// `load(path)` returns a Result; `project` picks what is compared (paths a file names differ
// between folders).
template <class Load, class Project>
void ExpectEveryKeyFallsBackToTheDefault(const std::filesystem::path& default_file, Load load,
                                         Project project) {
  auto reference = load(default_file);
  ASSERT_TRUE(reference) << reference.error().message();
  auto parsed = toml::parse_file(default_file.string());
  ASSERT_TRUE(parsed) << default_file;
  std::vector<std::string> leaves;
  Leaves(parsed.table(), "", leaves);
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const auto dir = std::filesystem::temp_directory_path() / ("kobito_fallback_" + test);
  std::filesystem::create_directories(dir);
  const auto user = dir / default_file.filename();
  for (const std::string& leaf : leaves) {
    std::ofstream(user, std::ios::trunc) << Without(parsed.table(), leaf);
    auto got = load(user);
    ASSERT_TRUE(got) << "without " << leaf << ": " << got.error().message();
    EXPECT_TRUE(project(*got) == project(*reference)) << "without " << leaf;
  }
  std::ofstream(user, std::ios::trunc) << "# nothing: every value is the default's\n";
  auto empty = load(user);
  ASSERT_TRUE(empty) << empty.error().message();
  EXPECT_TRUE(project(*empty) == project(*reference));
  EXPECT_GE(leaves.size(), 5u) << default_file;
  std::filesystem::remove_all(dir);
}

template <class Load>
void ExpectEveryKeyFallsBackToTheDefault(const std::filesystem::path& default_file, Load load) {
  ExpectEveryKeyFallsBackToTheDefault(default_file, load, [](const auto& d) { return d; });
}

}  // namespace kobito::test_support
