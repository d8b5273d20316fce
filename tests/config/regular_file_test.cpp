// Only regular files are read: what a user could name instead gets a message saying what it is.
#include "kobito/config/regular_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

namespace kobito {
namespace {

std::filesystem::path Dir() {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("kobito_regular_file_" + std::string(test->name()) + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string Refusal(const std::filesystem::path& path, std::uintmax_t max_bytes = 1 << 20) {
  auto read = ReadRegularFile(path, max_bytes);
  return read ? "read" : read.error().message();
}

TEST(RegularFile, ReadsAFileWhole) {
  const auto file = Dir() / "a.toml";
  std::ofstream(file) << "a = 1\n";
  EXPECT_EQ(ReadRegularFile(file, 1 << 20).value(), "a = 1\n");
}

TEST(RegularFile, RefusesWhatIsNotAFileBeforeOpeningIt) {
  const auto dir = Dir();
  EXPECT_EQ(Refusal(dir), dir.string() + ": is a folder, not a file");
  EXPECT_EQ(Refusal(dir / "none"), (dir / "none").string() + ": no such file");
  EXPECT_EQ(Refusal("/dev/zero"),
            "/dev/zero: is not a regular file (a FIFO, device or socket); give a file");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);  // opening it would block
  EXPECT_EQ(Refusal(dir / "fifo"), (dir / "fifo").string() +
                                       ": is not a regular file (a FIFO, device or socket); give a "
                                       "file");
  std::filesystem::create_symlink(dir / "loop", dir / "loop");
  EXPECT_EQ(Refusal(dir / "loop"),
            (dir / "loop").string() + ": cannot read: Too many levels of symbolic links");
  const auto long_name = dir / std::string(300, 'x');
  EXPECT_EQ(Refusal(long_name), long_name.string() + ": cannot read: File name too long");
}

TEST(RegularFile, RefusesAFileOverTheCap) {
  const auto file = Dir() / "big";
  std::ofstream(file) << std::string((2 << 20) + 1, 'x');
  EXPECT_EQ(Refusal(file, 2 << 20),
            file.string() + ": 2097153 bytes is too large (at most 2 MiB are read)");
}

}  // namespace
}  // namespace kobito
