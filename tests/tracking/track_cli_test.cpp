// `kobito track` as a user runs it: a pose log and a tag track from the synthetic scene, a replay
// that reproduces the poses, and clear errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "../run_kobito.hpp"

namespace {

using kobito::test_support::Output;
using kobito::test_support::RunKobito;

std::filesystem::path TempDir() {
  auto dir =
      std::filesystem::temp_directory_path() / ("kobito_track_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

std::vector<std::string> Lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// "track " + args with {0} replaced by `dir`.
std::string TrackArgs(std::string args, const std::filesystem::path& dir) {
  for (size_t at; (at = args.find("{0}")) != std::string::npos;) args.replace(at, 3, dir.string());
  return "track " + args;
}

TEST(TrackCli, SyntheticRunWritesPosesWithTruthAndAReplayReproducesThem) {
  const auto dir = TempDir();
  Output live = RunKobito(
      TrackArgs("--source synthetic --frames 15 --out {0}/live.jsonl --record {0}/run.ktt", dir));
  ASSERT_EQ(live.exit_code, 0) << live.text;
  EXPECT_NE(live.text.find("15 frames in"), std::string::npos) << live.text;
  EXPECT_NE(live.text.find("can vs ground truth: "), std::string::npos) << live.text;
  EXPECT_TRUE(std::regex_search(
      live.text, std::regex(R"(frames/s \| table +\d+\.\d tags, \d+\.\d\d px \| can)")))
      << live.text;
  const auto poses = Lines(dir / "live.jsonl");
  ASSERT_EQ(poses.size(), 15u);
  EXPECT_TRUE(poses[3].starts_with(R"({"t": 0.1, "frame": 3, "stamp_ns": )")) << poses[3];
  EXPECT_NE(poses[3].find(R"("tracked": true, "held": false)"), std::string::npos) << poses[3];
  EXPECT_NE(poses[3].find(R"(, "truth": {"can": {"p": [)"), std::string::npos) << poses[3];

  Output replay = RunKobito(TrackArgs("--source track:{0}/run.ktt --out {0}/replay.jsonl", dir));
  ASSERT_EQ(replay.exit_code, 0) << replay.text;
  const auto replayed = Lines(dir / "replay.jsonl");
  ASSERT_EQ(replayed.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i)  // the same bytes, but for the live run's ground truth
    EXPECT_EQ(replayed[i], poses[i].substr(0, poses[i].find(R"(, "truth": )")) + "}")
        << "line " << i;

  Output again = RunKobito(TrackArgs("--source synthetic --frames 2 --record {0}/run.ktt", dir));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.text.find("run.ktt: already exists; not overwriting it"), std::string::npos)
      << again.text;
  std::filesystem::remove_all(dir);
}

std::string Bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Issue 14: `track --source track:X --record Y` wrote a track of its header alone. It records the
// replayed detections: a copy of X, byte for byte, or its first --frames.
TEST(TrackCli, RecordingAReplayedTrackCopiesItsFrames) {
  const auto dir = TempDir();
  Output live = RunKobito(TrackArgs("--source synthetic --frames 12 --record {0}/run.ktt", dir));
  ASSERT_EQ(live.exit_code, 0) << live.text;
  Output copy = RunKobito(TrackArgs("--source track:{0}/run.ktt --record {0}/copy.ktt", dir));
  ASSERT_EQ(copy.exit_code, 0) << copy.text;
  EXPECT_EQ(Bytes(dir / "copy.ktt"), Bytes(dir / "run.ktt"));
  Output first =
      RunKobito(TrackArgs("--source track:{0}/run.ktt --frames 5 --record {0}/first.ktt", dir));
  ASSERT_EQ(first.exit_code, 0) << first.text;
  const std::string run = Bytes(dir / "run.ktt"), head = Bytes(dir / "first.ktt");
  EXPECT_LT(head.size(), run.size());
  EXPECT_EQ(head, run.substr(0, head.size()));
  Output again = RunKobito(TrackArgs("--source track:{0}/first.ktt", dir));
  ASSERT_EQ(again.exit_code, 0) << again.text;
  EXPECT_NE(again.text.find("5 frames in"), std::string::npos) << again.text;
  EXPECT_EQ(again.text.find("warning"), std::string::npos) << again.text;
  std::filesystem::remove_all(dir);
}

TEST(TrackCli, NoCameraIsAClearFailure) {
  if (std::filesystem::exists("/dev/video0")) GTEST_SKIP() << "a camera is present";
  Output r = RunKobito("track --source v4l2:/dev/video0 --frames 5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.text,
            "kobito track: /dev/video0: cannot open the camera: No such file or directory\n");
}

TEST(TrackCli, UnknownSourceAndCorruptTrackAreBadInput) {
  Output r = RunKobito("track --source webcam");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.text.find("unknown source 'webcam'"), std::string::npos) << r.text;
  const auto dir = TempDir();
  std::ofstream(dir / "junk.ktt") << "not a track";
  Output junk = RunKobito("track --source track:" + (dir / "junk.ktt").string());
  EXPECT_EQ(junk.exit_code, 2);
  EXPECT_NE(junk.text.find("not a tag track (no KOBITOTT magic at the start)"), std::string::npos)
      << junk.text;
  std::filesystem::remove_all(dir);
}

}  // namespace
