// Record files on a full disk (record_file.hpp), through the seam: a record is on the disk whole
// or not at all, a running installation's appends drop records while the disk is full and try it
// again once a retry period later, and the batch commands' writes fail naming the reason.
#include "kobito/config/record_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>

namespace kobito {
namespace {

// A disk with `room` bytes left: a write goes in as far as there is room (a short write), then
// fails with ENOSPC, like ext4 or tmpfs when full.
class SmallDisk final : public DiskSeam {
 public:
  explicit SmallDisk(std::int64_t room_left) : room(room_left) {}
  ssize_t Write(int fd, std::span<const std::byte> bytes, off_t at) override {
    ++calls;
    if (room <= 0) {
      errno = ENOSPC;
      return -1;
    }
    const auto n = std::min<std::int64_t>(room, std::int64_t(bytes.size()));
    const ssize_t written = ::pwrite(fd, bytes.data(), size_t(n), at);
    if (written > 0) room -= written;
    return written;
  }
  std::int64_t room;
  int calls = 0;
};

struct TempFile {
  TempFile() {
    path = std::filesystem::temp_directory_path() /
           fmt::format("kobito_record_file_{}_{}", ::getpid(),
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  }
  ~TempFile() {
    ::close(fd);
    std::filesystem::remove(path);
  }
  std::string Text() const {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  std::filesystem::path path;
  int fd = -1;
};

constexpr StampNs kSecond = 1'000'000'000;

TEST(RecordFile, AFullDiskDropsWholeRecordsRetriesASecondLaterAndResumes) {
  TempFile file;
  SmallDisk disk(20);  // room for two 8-byte lines and half of a third
  const ScopedDiskSeam seam(disk);
  RecordFile records(file.fd, 0);
  auto append = [&](std::string_view line, StampNs t) {
    auto appended = records.Append(line, t, file.path.string());
    EXPECT_TRUE(appended) << appended.error().message();
    return appended.value_or(Appended::kWritten);
  };
  EXPECT_EQ(append("tick 0\n", 0), Appended::kWritten);
  EXPECT_EQ(append("tick 1\n", kSecond / 60), Appended::kWritten);
  // The third goes in by 6 of its 7 bytes: cut off again, the file ends at the second's newline.
  EXPECT_EQ(append("tick 2\n", 2 * kSecond / 60), Appended::kFull);
  EXPECT_EQ(file.Text(), "tick 0\ntick 1\n");
  EXPECT_EQ(records.size(), 14);
  EXPECT_TRUE(records.full());
  // Not tried again for a second of the caller's clock: no write reaches the disk.
  const int calls = disk.calls;
  for (int k = 3; k < 60; ++k)
    EXPECT_EQ(append(fmt::format("tick {}\n", k), k * kSecond / 60), Appended::kDropped) << k;
  EXPECT_EQ(disk.calls, calls);
  // A second after the failure, tried: still full.
  EXPECT_EQ(append("tick 62\n", 62 * kSecond / 60), Appended::kDropped);
  EXPECT_EQ(disk.calls, calls + 1);
  // Space again: the next try (a second after the last) goes in, after the last whole record.
  disk.room = 1000;
  EXPECT_EQ(append("tick 100\n", 100 * kSecond / 60), Appended::kDropped);
  EXPECT_EQ(append("tick 123\n", 123 * kSecond / 60), Appended::kResumed);
  EXPECT_EQ(records.dropped(), 60);  // ticks 2 to 59, 62 and 100
  EXPECT_FALSE(records.full());
  EXPECT_EQ(append("tick 124\n", 124 * kSecond / 60), Appended::kWritten);
  EXPECT_EQ(file.Text(), "tick 0\ntick 1\ntick 123\ntick 124\n");
  EXPECT_EQ(records.dropped_total(), 60);
}

TEST(RecordFile, ABatchWriteOnAFullDiskFailsNamingTheReasonAndLeavesNoHalfRecord) {
  TempFile file;
  SmallDisk disk(10);
  const ScopedDiskSeam seam(disk);
  RecordFile records(file.fd, 0);
  ASSERT_TRUE(records.Write("header\n", "state.jsonl.partial"));
  auto written = records.Write("line one\n", "state.jsonl.partial");
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().message(), "state.jsonl.partial: No space left on device");
  EXPECT_EQ(file.Text(), "header\n");
}

TEST(RecordFile, OtherWriteErrorsAreErrorsEvenForARunningInstallation) {
  RecordFile records(-1, 0);  // a bad descriptor: EBADF
  auto appended = records.Append("tick\n", 0, "state.jsonl");
  ASSERT_FALSE(appended);
  EXPECT_EQ(appended.error().message(), "state.jsonl: Bad file descriptor");
}

}  // namespace
}  // namespace kobito
