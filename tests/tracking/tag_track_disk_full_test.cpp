// A tag track recorded onto a full disk (docs/tag-track-format.md, "A full disk"): a record cut
// short is cut back, so the track reads to its last whole frame at any moment; a running
// installation's recording drops frames while the disk is full and goes on when it has room
// again, leaving a gap of frames and stamps; a batch recording fails naming the reason. Through
// the record files' seam, and on a real full tmpfs when the test may mount one (root).
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include "fixture.hpp"
#include "kobito/config/record_file.hpp"
#include "kobito/tracking/tag_track.hpp"

namespace kobito::tracking {
namespace {

std::filesystem::path FreshDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / fmt::format("kobito_{}_{}", name, ::getpid());
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

// A disk with `room` bytes left: a write goes in as far as there is room, then fails ENOSPC.
class SmallDisk final : public DiskSeam {
 public:
  ssize_t Write(int fd, std::span<const std::byte> bytes, off_t at) override {
    if (room <= 0) {
      errno = ENOSPC;
      return -1;
    }
    const ssize_t n = ::pwrite(fd, bytes.data(), std::min(size_t(room), bytes.size()), at);
    if (n > 0) room -= n;
    return n;
  }
  std::int64_t room = 1 << 30;
};

// Frame i of a small recording, 250 ms apart, with one detection.
TagTrackFrame FrameAt(std::int64_t i) {
  return {.frame = i,
          .stamp_ns = i * 250'000'000,
          .width_px = 1280,
          .height_px = 720,
          .full_frame = true,
          .detections = {{.id = 3, .hamming = 0, .margin = 40, .corners_px = {}}}};
}

std::vector<std::int64_t> FramesOf(const std::filesystem::path& path) {
  auto track = ReadTagTrack(path);
  EXPECT_TRUE(track) << track.error().message();
  if (!track) return {};
  EXPECT_FALSE(track->warning) << *track->warning;
  std::vector<std::int64_t> frames;
  for (const TagTrackFrame& f : track->frames) frames.push_back(f.frame);
  return frames;
}

TEST(TagTrackDiskFull, ARunningRecordingDropsWholeFramesAndGoesOnWhenThereIsRoom) {
  DefaultData d = LoadDefaultData();
  const auto path = FreshDir("track_disk_full") / "t.ktt";
  SmallDisk disk;
  const ScopedDiskSeam seam(disk);
  auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  ASSERT_TRUE(writer) << writer.error().message();
  std::vector<Appended> got;
  for (std::int64_t i = 0; i < 10; ++i) {
    if (i == 3) disk.room = 10;       // frame 3's record goes in by 10 bytes, then the disk is full
    if (i == 5) disk.room = 1 << 30;  // room again; tried at frame 7, a second after frame 3
    auto appended = writer->AppendOrDrop(FrameAt(i));
    ASSERT_TRUE(appended) << appended.error().message();
    got.push_back(*appended);
    if (i == 4) {
      EXPECT_EQ(FramesOf(path), (std::vector<std::int64_t>{0, 1, 2}));  // whole, at any moment
    }
  }
  using enum Appended;
  EXPECT_EQ(got, (std::vector<Appended>{kWritten, kWritten, kWritten, kFull, kDropped, kDropped,
                                        kDropped, kResumed, kWritten, kWritten}));
  EXPECT_EQ(writer->records().dropped_total(), 4);
  EXPECT_EQ(writer->frames(), 6);
  ASSERT_TRUE(writer->Close());
  EXPECT_EQ(FramesOf(path), (std::vector<std::int64_t>{0, 1, 2, 7, 8, 9}));
}

TEST(TagTrackDiskFull, ABatchRecordingFailsNamingTheFileFrameAndReasonAndStaysReadable) {
  DefaultData d = LoadDefaultData();
  const auto path = FreshDir("track_disk_full_batch") / "t.ktt";
  SmallDisk disk;
  const ScopedDiskSeam seam(disk);
  auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  ASSERT_TRUE(writer) << writer.error().message();
  for (std::int64_t i = 0; i < 3; ++i) ASSERT_TRUE(writer->Append(FrameAt(i)));
  disk.room = 10;
  auto appended = writer->Append(FrameAt(3));
  ASSERT_FALSE(appended);
  EXPECT_EQ(appended.error().message(),
            fmt::format("{}: cannot write frame 3: No space left on device", path.string()));
  ASSERT_TRUE(writer->Close());
  EXPECT_EQ(FramesOf(path), (std::vector<std::int64_t>{0, 1, 2}));
}

// A real full disk: a 1 MiB tmpfs, filled up by another file while the track is recorded, then
// emptied. Mounting needs root (CAP_SYS_ADMIN); without it the test says so and skips.
class SmallTmpfs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir("track_tmpfs");
    if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs (not root)";
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=1m") != 0)
      GTEST_SKIP() << "cannot mount a small tmpfs: " << std::strerror(errno);
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) {
      EXPECT_EQ(::umount2(dir_.c_str(), MNT_DETACH), 0) << std::strerror(errno);
    }
    std::filesystem::remove_all(dir_);
  }
  // Writes zeros to `file` until the disk is full.
  static void Fill(const std::filesystem::path& file) {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0) << std::strerror(errno);
    const std::vector<char> zeros(4096, 0);
    while (::write(fd, zeros.data(), zeros.size()) > 0) {
    }
    EXPECT_EQ(errno, ENOSPC);
    ::close(fd);
  }
  std::filesystem::path dir_;
  bool mounted_ = false;
};

TEST_F(SmallTmpfs, ARecordingOnARealFullDiskDropsFramesAndResumes) {
  DefaultData d = LoadDefaultData();
  const auto path = dir_ / "t.ktt";
  auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  ASSERT_TRUE(writer) << writer.error().message();
  std::int64_t i = 0;
  for (; i < 3; ++i) ASSERT_TRUE(writer->AppendOrDrop(FrameAt(i)));
  Fill(dir_ / "filler");
  // The track's last page may hold a few more records; then the disk is full.
  std::optional<std::int64_t> full_at;
  for (; i < 1000 && !full_at; ++i) {
    auto appended = writer->AppendOrDrop(FrameAt(i));
    ASSERT_TRUE(appended) << appended.error().message();
    if (*appended == Appended::kFull) full_at = i;
  }
  ASSERT_TRUE(full_at) << "the disk never filled up";
  const std::vector<std::int64_t> before = FramesOf(path);
  ASSERT_FALSE(before.empty());
  EXPECT_EQ(before.back(), *full_at - 1);  // every frame before the first dropped one, whole
  std::filesystem::remove(dir_ / "filler");
  // Tried again a second (4 frames) after the failure: written from there on.
  std::int64_t resumed_at = -1;
  for (; i < *full_at + 10; ++i) {
    auto appended = writer->AppendOrDrop(FrameAt(i));
    ASSERT_TRUE(appended) << appended.error().message();
    if (*appended == Appended::kResumed) resumed_at = i;
  }
  EXPECT_EQ(resumed_at, *full_at + 4);
  ASSERT_TRUE(writer->Close());
  const std::vector<std::int64_t> frames = FramesOf(path);
  EXPECT_EQ(frames.size(), before.size() + 6);  // full_at + 4 ... full_at + 9
  EXPECT_EQ(frames[before.size()], *full_at + 4);
}

}  // namespace
}  // namespace kobito::tracking
