// Tag tracks: round trip, byte-identical replay, cut-off tail, corrupt and out-of-range records.
#include "kobito/tracking/tag_track.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <random>

#include "fixture.hpp"
#include "kobito/tracking/pose_log.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::tracking {
namespace {

std::filesystem::path TempPath(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() /
           fmt::format("kobito_{}_{}_{}",
                       ::testing::UnitTest::GetInstance()->current_test_info()->name(), ::getpid(),
                       name);
  std::filesystem::remove(p);
  return p;
}

std::vector<std::uint8_t> ReadBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A short live run on rendered frames: records the track, returns the pose log.
std::string LiveRun(const DefaultData& d, const std::filesystem::path& track, int frames) {
  auto renderer = SceneRenderer::Create(d.tracking, d.scene.look, TableTop(d.world));
  auto detector = TagDetector::Create(d.tracking.detector);
  auto writer = TagTrackWriter::Create(track, HeaderFor(d.tracking));
  EXPECT_TRUE(writer) << writer.error().message();
  Tracker tracker(d.tracking);
  std::string log;
  std::vector<TagDetection> found;
  for (int i = 0; i < frames; ++i) {
    Frame frame{renderer->Render(ScriptedTruth(d.scene.motion, d.tracking.can_size_m, i), i),
                StampNs(1'000'000'000) + StampNs(i) * 33'333'333, i};
    const TrackOutput& out = TrackFrame(*detector, tracker, frame, found);
    EXPECT_TRUE(writer->Append(
        {i, frame.stamp_ns, frame.image.width, frame.image.height, out.full_frame, found}));
    log += PoseLogLine(out, i / 30.0, std::nullopt).value() + "\n";
  }
  return log;
}

std::string Replay(const DefaultData& d, const TagTrack& track) {
  auto def = WithRecordedModels(d.tracking, track.header);
  EXPECT_TRUE(def) << def.error().message();
  Tracker tracker(*def);
  std::string log;
  for (const TagTrackFrame& f : track.frames) {
    const TrackOutput& out = tracker.Update(f.stamp_ns, f.frame, f.detections, f.full_frame);
    log += PoseLogLine(out, double(f.frame) / 30.0, std::nullopt).value() + "\n";
  }
  return log;
}

TEST(TagTrack, ReplayReproducesTheLivePoseLogByteForByte) {
  DefaultData d = LoadDefaultData();
  const auto path = TempPath("live.ktt");
  const std::string live = LiveRun(d, path, 20);
  auto track = ReadTagTrack(path);
  ASSERT_TRUE(track) << track.error().message();
  EXPECT_FALSE(track->warning);
  ASSERT_EQ(track->frames.size(), 20u);
  EXPECT_GT(track->frames[5].detections.size(), 5u);
  EXPECT_EQ(Replay(d, *track), live);
  // Recording again over the same file is refused: nothing a user made is overwritten.
  auto again = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().message().find("already exists"), std::string::npos);
  std::filesystem::remove(path);
}

// A synthetic track without rendering, for the format tests.
std::vector<std::uint8_t> SmallTrack(const DefaultData& d, int frames) {
  const auto path = TempPath("small.ktt");
  auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  EXPECT_TRUE(writer);
  std::mt19937 rng(1);
  const SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  for (int i = 0; i < frames; ++i) {
    TagTrackFrame f{i, StampNs(i) * 33'333'333, 1280, 720, true, {}};
    AppendSyntheticDetections(d.tracking.camera, d.tracking.can,
                              Inverse(truth.T_table_camera) * truth.T_table_can, 0.1, rng,
                              f.detections);
    EXPECT_TRUE(writer->Append(f));
  }
  writer = std::unexpected(Error{});  // closes the file
  auto bytes = ReadBytes(path);
  std::filesystem::remove(path);
  return bytes;
}

TEST(TagTrack, RoundTripKeepsEveryValue) {
  DefaultData d = LoadDefaultData();
  auto bytes = SmallTrack(d, 5);
  auto track = ParseTagTrack(bytes, "t.ktt");
  ASSERT_TRUE(track) << track.error().message();
  ASSERT_EQ(track->frames.size(), 5u);
  EXPECT_EQ(track->header.camera.fx_px, d.tracking.camera.fx_px);
  EXPECT_EQ(track->header.camera.distortion, d.tracking.camera.distortion);
  ASSERT_EQ(track->header.layouts.size(), 2u);
  EXPECT_EQ(track->header.layouts[1].tags[2].T_object_tag.q, d.tracking.can.tags[2].T_object_tag.q);
  EXPECT_EQ(track->frames[3].stamp_ns, 3 * 33'333'333);
  EXPECT_FALSE(track->frames[3].detections.empty());
}

TEST(TagTrack, CutOffTailIsAWarningAndKeepsTheFramesBefore) {
  DefaultData d = LoadDefaultData();
  auto bytes = SmallTrack(d, 5);
  bytes.resize(bytes.size() - 10);
  auto track = ParseTagTrack(bytes, "t.ktt");
  ASSERT_TRUE(track) << track.error().message();
  EXPECT_EQ(track->frames.size(), 4u);
  ASSERT_TRUE(track->warning);
  EXPECT_NE(track->warning->find("record 5"), std::string::npos) << *track->warning;
  EXPECT_NE(track->warning->find("cut off"), std::string::npos) << *track->warning;
}

TEST(TagTrack, CorruptRecordIsAnErrorNamingItsNumber) {
  DefaultData d = LoadDefaultData();
  const auto good = SmallTrack(d, 5);
  auto track = ParseTagTrack(good, "t.ktt");
  ASSERT_TRUE(track);
  // Flip one byte inside the third frame's record (record 3).
  size_t at = 12;
  std::vector<size_t> starts;
  while (at < good.size()) {
    starts.push_back(at);
    std::uint32_t len;
    std::memcpy(&len, good.data() + at, 4);
    at += 8 + len;
  }
  auto bad = good;
  bad[starts[3] + 20] ^= 0x10;
  auto r = ParseTagTrack(bad, "t.ktt");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            fmt::format("t.ktt: record 3 (byte {}): checksum mismatch: the record is corrupt",
                        starts[3]));
}

TEST(TagTrack, OutOfRangeRecordIsAnErrorNamingItsNumber) {
  DefaultData d = LoadDefaultData();
  const auto path = TempPath("range.ktt");
  auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  ASSERT_TRUE(writer);
  TagDetection far{.id = 1, .hamming = 0, .margin = 50.f, .corners_px = {}};
  far.corners_px = {glm::dvec2(10, 10), glm::dvec2(20, 10), glm::dvec2(20, 20),
                    glm::dvec2(10, 9000)};
  ASSERT_TRUE(writer->Append({0, 0, 1280, 720, true, {}}));
  ASSERT_TRUE(writer->Append({1, 10, 1280, 720, true, {far}}));
  writer = std::unexpected(Error{});
  auto r = ReadTagTrack(path);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("record 2"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find("corner 3 at (10, 9000) is far outside the 1280x720 image"),
            std::string::npos)
      << r.error().message();
  std::filesystem::remove(path);
}

// A track of `header` and one frame without detections, written to `path`.
void WriteOneFrameTrack(const std::filesystem::path& path, const TagTrackHeader& header) {
  auto writer = TagTrackWriter::Create(path, header);
  ASSERT_TRUE(writer) << writer.error().message();
  ASSERT_TRUE(writer->Append({0, 0, header.camera.width_px, header.camera.height_px, true, {}}));
  ASSERT_TRUE(writer->Close());
}

TEST(TagTrack, AHeaderCameraOutsideTheCameraFilesBoundsIsAnError) {
  DefaultData d = LoadDefaultData();
  const auto path = TempPath("focal.ktt");
  TagTrackHeader header = HeaderFor(d.tracking);
  header.camera.fx_px = 1e308;  // the synthetic renderer of replay --frames-every threw on it
  WriteOneFrameTrack(path, header);
  auto r = ReadTagTrack(path);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("record 0 (byte 12): camera fx 1e+308 fy "), std::string::npos)
      << r.error().message();
  EXPECT_NE(r.error().message().find("focal lengths must be in (0, 100000] px"), std::string::npos)
      << r.error().message();
  std::filesystem::remove(path);
}

// The header's layouts are held to the config's layout checks (CheckLayouts): a layout without
// tags, a tag in both layouts, a layout of another family than the track's.
TEST(TagTrack, HeaderLayoutsGetTheChecksOfTheConfigsLayouts) {
  DefaultData d = LoadDefaultData();
  const int table_tag = d.tracking.table.tags.front().id;
  const std::pair<void (*)(TagTrackHeader&, int), std::string> cases[] = {
      {[](TagTrackHeader& h, int) { h.layouts[1].tags.clear(); }, "layout 'can' has no tags"},
      {[](TagTrackHeader& h, int id) { h.layouts[1].tags[0].id = id; },
       fmt::format("tag {} is in both the table and the can layout", table_tag)},
      {[](TagTrackHeader& h, int) { h.layouts[1].family = "tag25h9"; },
       "layout 'can' uses tag25h9 but the detector looks for tag36h11"},
      {[](TagTrackHeader& h, int) { h.layouts.pop_back(); },
       "the header lacks the \"table\" or the \"can\" layout"}};
  for (const auto& [edit, what] : cases) {
    const auto path = TempPath("layouts.ktt");
    TagTrackHeader header = HeaderFor(d.tracking);
    edit(header, table_tag);
    WriteOneFrameTrack(path, header);
    auto r = ReadTagTrack(path);
    ASSERT_FALSE(r) << what;
    EXPECT_EQ(r.error().message(), path.string() + ": record 0 (byte 12): " + what);
    std::filesystem::remove(path);
  }
}

// Where each record starts in a track's bytes.
std::vector<size_t> RecordStarts(const std::vector<std::uint8_t>& bytes) {
  std::vector<size_t> starts;
  for (size_t at = 12; at < bytes.size();) {
    starts.push_back(at);
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + at, 4);
    at += 8 + len;
  }
  return starts;
}

// Issue 14: a garbage length in record 5 of 30 was read as a cut-off tail: a warning, and 26
// frames dropped. A length that runs past the end but does not fit its record is an error; one
// inside the file fails the checksum.
TEST(TagTrack, AGarbageLengthInsideTheFileIsAnErrorNamingItsRecordAndByte) {
  DefaultData d = LoadDefaultData();
  const auto good = SmallTrack(d, 30);
  const auto starts = RecordStarts(good);
  ASSERT_EQ(starts.size(), 31u);
  std::uint32_t len5;
  std::memcpy(&len5, good.data() + starts[5], 4);
  const std::uint32_t detections = (len5 - 30) / 73;
  for (const std::uint32_t garbage : {0x00fffff0u, std::uint32_t(good.size())}) {
    auto bad = good;
    std::memcpy(bad.data() + starts[5], &garbage, 4);
    auto r = ParseTagTrack(bad, "t.ktt");
    ASSERT_FALSE(r) << garbage;
    EXPECT_EQ(r.error().message(),
              fmt::format("t.ktt: record 5 (byte {}): length {} does not fit the record's {} "
                          "detections ({} bytes): the record is corrupt",
                          starts[5], garbage, detections, len5));
  }
  auto bad = good;
  const std::uint32_t shorter = len5 - 73;
  std::memcpy(bad.data() + starts[5], &shorter, 4);
  auto r = ParseTagTrack(bad, "t.ktt");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            fmt::format("t.ktt: record 5 (byte {}): checksum mismatch: the record is corrupt",
                        starts[5]));
  // The same record cut by a crash is a tail: a warning, the 4 frames before it kept.
  auto cut = good;
  cut.resize(starts[5] + 8 + 40);
  auto tail = ParseTagTrack(cut, "t.ktt");
  ASSERT_TRUE(tail) << tail.error().message();
  EXPECT_EQ(tail->frames.size(), 4u);
  ASSERT_TRUE(tail->warning);
  EXPECT_EQ(*tail->warning,
            fmt::format("t.ktt: record 5 (byte {}): cut off after 48 bytes (a crash while "
                        "recording?); 4 frames read",
                        starts[5]));
}

// After a power cut a file can end in zeros where its last blocks were never written.
TEST(TagTrack, ATailOfZerosIsAWarningAndKeepsTheFramesBefore) {
  DefaultData d = LoadDefaultData();
  auto bytes = SmallTrack(d, 5);
  const size_t end = bytes.size();
  bytes.resize(end + 4096, 0);
  auto track = ParseTagTrack(bytes, "t.ktt");
  ASSERT_TRUE(track) << track.error().message();
  EXPECT_EQ(track->frames.size(), 5u);
  ASSERT_TRUE(track->warning);
  EXPECT_EQ(*track->warning,
            fmt::format("t.ktt: record 6 (byte {}): the last 4096 bytes are zeros (a power cut "
                        "while recording?); 5 frames read",
                        end));
}

// The writer names the file with its first frame: a recording stopped before it leaves nothing,
// and a track under its name always holds a frame.
TEST(TagTrack, ARecordingWithoutAFrameLeavesNoFile) {
  DefaultData d = LoadDefaultData();
  const auto path = TempPath("empty.ktt");
  {
    auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking));
    ASSERT_TRUE(writer) << writer.error().message();
    EXPECT_FALSE(std::filesystem::exists(path));
    ASSERT_TRUE(writer->Close());
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->Append({0, 0, 1280, 720, true, {}}));
  EXPECT_TRUE(std::filesystem::exists(path));  // named with its first frame, before Close
  auto track = ReadTagTrack(path);
  ASSERT_TRUE(track) << track.error().message();
  EXPECT_EQ(track->frames.size(), 1u);
  EXPECT_FALSE(track->warning);
  std::filesystem::remove(path);
}

// --force: the writer replacing a file leaves it as it was until the first frame, when the new
// track takes its name in one rename; nothing else is left in the folder, and without `replace`
// the file is refused.
TEST(TagTrack, ReplacingAFileKeepsItUntilTheFirstFrameThenRenamesTheTrackOverIt) {
  DefaultData d = LoadDefaultData();
  const auto dir = TempPath("replace");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto path = dir / "run.ktt";
  const std::string old = "the user's old track\n";
  std::ofstream(path, std::ios::binary) << old;
  auto files = [&] {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      names.push_back(e.path().filename().string());
    return names;
  };
  auto refused = TagTrackWriter::Create(path, HeaderFor(d.tracking));
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().message(), path.string() + ": already exists; not overwriting it");
  {
    auto stopped = TagTrackWriter::Create(path, HeaderFor(d.tracking), true);
    ASSERT_TRUE(stopped) << stopped.error().message();
    ASSERT_TRUE(stopped->Close());  // before a frame: the old file stays
  }
  const auto old_bytes = std::vector<std::uint8_t>(old.begin(), old.end());
  EXPECT_EQ(ReadBytes(path), old_bytes);
  EXPECT_EQ(files(), std::vector<std::string>{"run.ktt"});
  auto writer = TagTrackWriter::Create(path, HeaderFor(d.tracking), true);
  ASSERT_TRUE(writer) << writer.error().message();
  EXPECT_EQ(ReadBytes(path), old_bytes);
  ASSERT_TRUE(writer->Append({0, 0, 1280, 720, true, {}}));
  EXPECT_EQ(files(), std::vector<std::string>{"run.ktt"});  // renamed at the first frame
  ASSERT_TRUE(writer->Append({1, 33'333'333, 1280, 720, true, {}}));
  ASSERT_TRUE(writer->Close());
  auto track = ReadTagTrack(path);
  ASSERT_TRUE(track) << track.error().message();
  EXPECT_EQ(track->frames.size(), 2u);
  EXPECT_FALSE(track->warning);
  EXPECT_EQ(files(), std::vector<std::string>{"run.ktt"});
  std::filesystem::remove_all(dir);
}

// What the fuzz target (tag_track_fuzz.cpp, clang builds) does, deterministically: mutated
// tracks give a track or an error, never a crash (the sanitizers watch).
TEST(TagTrack, MutatedTracksNeverCrashTheReader) {
  DefaultData d = LoadDefaultData();
  const auto good = SmallTrack(d, 3);
  std::mt19937 rng(11);
  int errors = 0;
  for (int i = 0; i < 3000; ++i) {
    auto bytes = good;
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % bytes.size();
      switch (rng() % 3) {
        case 0:
          bytes[at] = std::uint8_t(rng());
          break;
        case 1:
          bytes.resize(at);
          break;
        default:
          bytes.insert(bytes.begin() + std::ptrdiff_t(at), std::uint8_t(rng()));
          break;
      }
      if (bytes.empty()) break;
    }
    errors += ParseTagTrack(bytes, "fuzz.ktt") ? 0 : 1;
  }
  EXPECT_GT(errors, 1000);
}

}  // namespace
}  // namespace kobito::tracking

namespace kobito::tracking {
namespace {

// A version-1 track kept in the repository (also the fuzz seed): the reader must keep reading it.
// Made by TagTrackWriter from the default data; a new format version adds a new sample beside it.
TEST(TagTrack, ReadsTheVersionOneSample) {
  auto track = ReadTagTrack(std::filesystem::path(KOBITO_TEST_DATA_DIR) /
                            "tracking/tag_track_corpus/two_frames.ktt");
  ASSERT_TRUE(track) << track.error().message();
  EXPECT_FALSE(track->warning);
  ASSERT_EQ(track->frames.size(), 2u);
  EXPECT_EQ(track->header.family, "tag36h11");
  ASSERT_EQ(track->header.layouts.size(), 2u);
  EXPECT_EQ(track->header.layouts[0].name, "table");
  EXPECT_EQ(track->header.layouts[1].name, "can");
  EXPECT_TRUE(track->frames[0].full_frame);
  EXPECT_EQ(track->frames[1].stamp_ns, 33'333'333);
  EXPECT_FALSE(track->frames[1].detections.empty());
}

}  // namespace
}  // namespace kobito::tracking
