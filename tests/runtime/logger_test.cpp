// The log: timestamped lines with their level; a file that would pass its size limit is rotated,
// and only keep_files old ones stay.
#include "kobito/runtime/logger.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <vector>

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
