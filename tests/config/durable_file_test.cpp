// The one file writer (durable_file.hpp): written beside the target as TARGET.partial, fsynced and
// renamed over it, then the folder fsynced. The old file survives a write that does not commit (a
// destroyed writer, a process killed mid-write, a rename that cannot be done), nothing but the
// target is left in the folder once it is committed, and errors name the path.
#include "kobito/config/durable_file.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "../runtime/temp_dir.hpp"

namespace kobito {
namespace {

namespace fs = std::filesystem;
using test_support::FreshDir;

std::string Read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename());
  return names;
}

TEST(PartialFile, CommitReplacesTheTargetWholeAndLeavesNothingElse) {
  const auto dir = FreshDir("out");
  const auto target = dir / "state.jsonl";
  std::ofstream(target) << "old\n";
  auto file = PartialFile::Create(target, "the state log");
  ASSERT_TRUE(file) << file.error().message();
  file->stream() << "new\n";
  EXPECT_EQ(Read(target), "old\n");  // not yet
  EXPECT_EQ(Names(dir), (std::set<std::string>{"state.jsonl", "state.jsonl.partial"}));
  ASSERT_TRUE(file->Commit());
  EXPECT_EQ(Read(target), "new\n");
  // The rename happened (the folder synced after it): the target alone, no .partial beside it.
  EXPECT_EQ(Names(dir), std::set<std::string>{"state.jsonl"});
}

TEST(PartialFile, WithoutCommitTheOldFileStaysAndNoPartialIsLeft) {
  const auto dir = FreshDir("out");
  const auto target = dir / "state.jsonl";
  std::ofstream(target) << "precious\n";
  {
    auto file = PartialFile::Create(target, "the state log");
    ASSERT_TRUE(file);
    file->stream() << "half";
  }
  EXPECT_EQ(Read(target), "precious\n");
  EXPECT_EQ(Names(dir), std::set<std::string>{"state.jsonl"});
}

TEST(PartialFile, AProcessKilledMidWriteLeavesTheOldFileWhole) {
  const auto dir = FreshDir("out");
  const auto target = dir / "site.toml";
  std::ofstream(target) << "precious = true\n";
  const fs::path partial = target.string() + ".partial";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // writes until killed, never commits
    auto file = PartialFile::Create(target, "the site file");
    if (!file) ::_exit(3);
    const std::string line(4096, 'x');
    for (;;) file->stream() << line << std::flush;
  }
  std::error_code ec;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (fs::file_size(partial, ec) < (1u << 20) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(child, SIGKILL);  // mid-write: no destructor, no cleanup
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  EXPECT_GE(fs::file_size(partial, ec), 1u << 20) << "the child never got going";

  // The target is the old file byte for byte; what was written is only under the .partial name.
  EXPECT_EQ(Read(target), "precious = true\n");
  // The next write starts the .partial over and leaves only the whole new file.
  ASSERT_TRUE(WriteFileAtomically(target, "new = 1\n", "the site file"));
  EXPECT_EQ(Read(target), "new = 1\n");
  EXPECT_EQ(Names(dir), std::set<std::string>{"site.toml"});
}

TEST(PartialFile, ACommitThatCannotTakeThePlaceLeavesTheTargetAndNoPartial) {
  const auto dir = FreshDir("out");
  const auto target = dir / "summary.json";
  fs::create_directories(target / "inside");  // a folder that is not empty: no rename over it
  auto written = WriteFileAtomically(target, "{}\n", "the summary");
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().message().rfind(
                target.string() + ": cannot finish the summary: cannot put the file in place: ", 0),
            0u)
      << written.error().message();
  EXPECT_TRUE(fs::is_directory(target / "inside"));
  EXPECT_EQ(Names(dir), std::set<std::string>{"summary.json"});
}

TEST(PartialFile, AMissingFolderIsNamed) {
  const auto target = FreshDir("out") / "no" / "such" / "summary.json";
  auto written = WriteFileAtomically(target, "{}", "the summary");
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().message(), target.string() + ": cannot write the summary");
}

TEST(WriteFileAtomically, WritesBinaryBytesAsGiven) {
  const auto target = FreshDir("out") / "view.png";
  const std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, '\r'};
  ASSERT_TRUE(WriteFileAtomically(target, png, "the view"));
  const std::string read = Read(target);
  ASSERT_EQ(read.size(), png.size());
  EXPECT_TRUE(std::equal(png.begin(), png.end(), read.begin(),
                         [](std::uint8_t a, char b) { return a == std::uint8_t(b); }));
}

TEST(RenameDurably, PutsTheFileInPlaceOrNamesTheTarget) {
  const auto dir = FreshDir("out");
  std::ofstream(dir / "track.new") << "new";
  std::ofstream(dir / "track") << "old";
  ASSERT_TRUE(RenameDurably(dir / "track.new", dir / "track"));
  EXPECT_EQ(Read(dir / "track"), "new");
  EXPECT_EQ(Names(dir), std::set<std::string>{"track"});
  auto missing = RenameDurably(dir / "track.new", dir / "track");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message().rfind(
                (dir / "track").string() + ": cannot put the file in place: ", 0),
            0u)
      << missing.error().message();
  EXPECT_EQ(Read(dir / "track"), "new");
}

TEST(SyncFolderOf, AFolderThatCannotBeOpenedIsNamed) {
  const auto dir = FreshDir("out");
  auto synced = SyncFolderOf(dir / "gone" / "file");
  ASSERT_FALSE(synced);
  EXPECT_EQ(synced.error().message(),
            (dir / "gone").string() + ": cannot open the folder: No such file or directory");
  EXPECT_TRUE(SyncFolderOf(dir / "file"));
}

}  // namespace
}  // namespace kobito
