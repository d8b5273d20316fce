// Output files written beside the target and renamed over it: the old file survives a run that
// does not commit, and errors name the path.
#include "kobito/runtime/partial_file.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "temp_dir.hpp"

namespace kobito::runtime {
namespace {

using test_support::FreshDir;

std::string Read(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PartialFile, CommitReplacesTheTargetWhole) {
  const auto target = FreshDir("out") / "state.jsonl";
  std::ofstream(target) << "old\n";
  auto file = PartialFile::Create(target, "the state log");
  ASSERT_TRUE(file) << file.error().message();
  file->stream() << "new\n";
  EXPECT_EQ(Read(target), "old\n");  // not yet
  ASSERT_TRUE(file->Commit());
  EXPECT_EQ(Read(target), "new\n");
  EXPECT_FALSE(std::filesystem::exists(target.string() + ".partial"));
}

TEST(PartialFile, WithoutCommitTheOldFileStaysAndNoPartialIsLeft) {
  const auto target = FreshDir("out") / "state.jsonl";
  std::ofstream(target) << "precious\n";
  {
    auto file = PartialFile::Create(target, "the state log");
    ASSERT_TRUE(file);
    file->stream() << "half";
  }
  EXPECT_EQ(Read(target), "precious\n");
  EXPECT_FALSE(std::filesystem::exists(target.string() + ".partial"));
}

TEST(PartialFile, AMissingFolderIsNamed) {
  const auto target = FreshDir("out") / "no" / "such" / "summary.json";
  auto written = WriteFileAtomically(target, "{}", "the summary");
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().message(), target.string() + ": cannot write the summary");
}

}  // namespace
}  // namespace kobito::runtime
