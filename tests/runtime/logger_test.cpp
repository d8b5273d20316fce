// The log: timestamped lines with their level; a file that would pass its size limit is rotated,
// and only keep_files old ones stay; a full disk keeps lines out of the file, not the console, and
// the file goes on when there is room again.
#include "kobito/runtime/logger.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <fstream>
#include <regex>
#include <thread>
#include <vector>

#include "kobito/config/record_file.hpp"
#include "temp_dir.hpp"

namespace kobito::runtime {
namespace {

using test_support::FreshDir;

std::vector<std::string> Lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(Logger, LinesCarryTimeAndLevelAndLowerLevelsAreDropped) {
  const auto file = FreshDir("log") / "sub" / "kobito.log";  // the folder is created
  auto log = Logger::Open(
      {.file = file, .max_file_bytes = 1'000'000, .keep_files = 2, .level = LogLevel::kInfo},
      /*console=*/false);
  ASSERT_TRUE(log) << log.error().message();
  log->Debug("not written");
  log->Info("camera {}: {}x{}", "/dev/video0", 1280, 720);
  log->Warn("no frames for {:.1f} s", 1.0);
  const auto lines = Lines(file);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(std::regex_match(
      lines[0],
      std::regex(R"(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} info  camera /dev/video0: 1280x720)")))
      << lines[0];
  EXPECT_TRUE(lines[1].ends_with(" warn  no frames for 1.0 s")) << lines[1];
}

TEST(Logger, RotatesAtTheSizeLimitAndKeepsTheGivenNumberOfFiles) {
  const auto dir = FreshDir("log");
  const auto file = dir / "kobito.log";
  constexpr std::int64_t kLimit = 1000;
  {
    auto log = Logger::Open(
        {.file = file, .max_file_bytes = kLimit, .keep_files = 3, .level = LogLevel::kInfo}, false);
    ASSERT_TRUE(log) << log.error().message();
    for (int i = 0; i < 200; ++i) log->Info("line {:03} of the rotation test", i);  // ~58 bytes
  }
  // 200 lines of 58 bytes = 11.6 kB: about a dozen files were started, four are left.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::ranges::sort(names);
  EXPECT_EQ(names, (std::vector<std::string>{"kobito.log", "kobito.log.1", "kobito.log.2",
                                             "kobito.log.3"}));
  for (const auto& name : names)
    EXPECT_LE(std::filesystem::file_size(dir / name), std::uintmax_t(kLimit)) << name;
  // Newest in kobito.log, older in .1, .2, .3, every line whole.
  const auto current = Lines(file);
  ASSERT_FALSE(current.empty());
  EXPECT_TRUE(current.back().ends_with("line 199 of the rotation test")) << current.back();
  const auto oldest = Lines(dir / "kobito.log.3"), older = Lines(dir / "kobito.log.2");
  ASSERT_FALSE(oldest.empty());
  ASSERT_FALSE(older.empty());
  EXPECT_LT(oldest.back().substr(oldest.back().size() - 25),
            older.front().substr(older.front().size() - 25));
  for (const auto& name : names)
    for (const auto& line : Lines(dir / name))
      EXPECT_TRUE(line.ends_with(" of the rotation test")) << name << ": " << line;
}

TEST(Logger, AnUnwritableFolderIsNamed) {
  const auto blocker = FreshDir("log") / "file";
  std::ofstream(blocker) << "a file where the folder should be";
  auto log = Logger::Open({.file = blocker / "kobito.log"}, false);
  ASSERT_FALSE(log);
  EXPECT_NE(log.error().message().find(blocker.string()), std::string::npos)
      << log.error().message();
}

// The disk, full while `full` is set.
class SwitchedDisk final : public DiskSeam {
 public:
  ssize_t Write(int fd, std::span<const std::byte> bytes, off_t at) override {
    if (full) {
      errno = ENOSPC;
      return -1;
    }
    return ::pwrite(fd, bytes.data(), bytes.size(), at);
  }
  bool full = false;
};

TEST(Logger, AFullDiskKeepsLinesOutOfTheFileSaysSoOnceAndTheFileGoesOnWithTheCount) {
  const auto file = FreshDir("log") / "kobito.log";
  SwitchedDisk disk;
  const ScopedDiskSeam seam(disk);
  auto log = Logger::Open({.file = file, .max_file_bytes = 1'000'000}, /*console=*/false);
  ASSERT_TRUE(log) << log.error().message();
  log->Info("one");
  disk.full = true;
  ::testing::internal::CaptureStderr();
  log->Info("two");
  log->Warn("three");
  disk.full = false;
  log->Info("four");  // not tried again yet: a second after the failure
  const std::string said = ::testing::internal::GetCapturedStderr();
  const std::string full = "kobito: disk full: " + file.string() + ": log lines from ";
  ASSERT_NE(said.find(full), std::string::npos) << said;
  EXPECT_EQ(said.find(full, said.find(full) + 1), std::string::npos) << "once:\n" << said;
  EXPECT_NE(said.find("are not written to it (the console has them); retrying"), std::string::npos)
      << said;
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  log->Info("five");
  const auto lines = Lines(file);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_TRUE(lines[0].ends_with("info  one")) << lines[0];
  EXPECT_TRUE(lines[1].ends_with("info  five")) << lines[1];
  EXPECT_TRUE(lines[2].ends_with("warn  disk space again: " + file.string() +
                                 ": 3 log lines were not written to it while the disk was full"))
      << lines[2];
  EXPECT_EQ(log->lost_lines(), 3);
}

TEST(Throttle, LetsOneReportThroughPerPeriod) {
  Throttle t(1.0);
  EXPECT_TRUE(t.Ready(0));
  EXPECT_FALSE(t.Ready(500'000'000));
  EXPECT_FALSE(t.Ready(999'999'999));
  EXPECT_TRUE(t.Ready(1'000'000'000));
  EXPECT_FALSE(t.Ready(1'500'000'000));
}

}  // namespace
}  // namespace kobito::runtime
