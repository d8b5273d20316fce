// `kobito track` as a user runs it: a pose log and a tag track from the synthetic scene, a replay
// that reproduces the poses, the detection log of both, the console's line, warnings and clear
// errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <vector>

#include "../run_kobito.hpp"
#include "apriltag_ros_fixture.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/tag_track.hpp"

namespace {

using kobito::test_support::Output;
using kobito::test_support::RunKobito;
namespace tr = kobito::tracking;
using kobito::TagLayout;

const std::string kDemoTrack = std::string(KOBITO_TEST_DATA_DIR) + "/replay/demo_10s.ktt";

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
  EXPECT_NE(again.text.find("kobito track: --record " + (dir / "run.ktt").string() +
                            ": already exists; use --force to replace it"),
            std::string::npos)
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

// The detection log of the live run and the one a replay of its track prints to stdout: the same
// bytes, and every detection the track recorded, corner for corner to the bit.
TEST(TrackCli, DetectionsOfTheLiveRunAndOfItsTrackAreWhatTheTrackRecords) {
  const auto dir = TempDir();
  Output live = RunKobito(TrackArgs(
      "--source synthetic --frames 40 --record {0}/run.ktt --detections {0}/live.jsonl", dir));
  ASSERT_EQ(live.exit_code, 0) << live.text;
  // stdout alone: the console's lines go to stderr.
  const std::string replay = TrackArgs(
      "--source track:{0}/run.ktt --detections - >{0}/stdout.jsonl 2>{0}/stderr.txt", dir);
  const int status = std::system((std::string(KOBITO_EXE) + " " + replay).c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const auto lines = Lines(dir / "live.jsonl"), printed = Lines(dir / "stdout.jsonl");
  EXPECT_EQ(printed, lines);
  const auto err = Lines(dir / "stderr.txt");
  ASSERT_FALSE(err.empty());
  EXPECT_TRUE(err.back().starts_with("40 frames in")) << err.back();

  auto track = tr::ReadTagTrack(dir / "run.ktt");
  ASSERT_TRUE(track) << track.error().message();
  ASSERT_EQ(track->frames.size(), 40u);
  ASSERT_EQ(lines.size(), 40u);
  int roi = 0, detections = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const tr::TagTrackFrame& f = track->frames[i];
    const auto j = nlohmann::json::parse(lines[i]);
    EXPECT_EQ(j["frame"].get<std::int64_t>(), f.frame);
    EXPECT_EQ(j["stamp_ns"].get<std::int64_t>(), f.stamp_ns);
    EXPECT_EQ(j["t"].get<double>(), double(f.stamp_ns - track->frames[0].stamp_ns) * 1e-9);
    EXPECT_EQ(j["pass"], f.full_frame ? "full" : "roi") << lines[i];
    if (!f.full_frame) {
      ++roi;
      ASSERT_TRUE(j["regions"].is_array()) << lines[i];
      EXPECT_FALSE(j["regions"].empty()) << lines[i];
      for (const auto& r : j["regions"]) {  // x, y, width, height inside the 1280x720 image
        EXPECT_GE(r[0].get<int>(), 0);
        EXPECT_GT(r[2].get<int>(), 0);
        EXPECT_LE(r[0].get<int>() + r[2].get<int>(), 1280);
        EXPECT_LE(r[1].get<int>() + r[3].get<int>(), 720);
      }
    } else {
      EXPECT_FALSE(j.contains("regions")) << lines[i];
    }
    ASSERT_EQ(j["detections"].size(), f.detections.size()) << "frame " << f.frame;
    for (size_t k = 0; k < f.detections.size(); ++k) {
      const tr::TagDetection& d = f.detections[k];
      const auto& o = j["detections"][k];
      EXPECT_EQ(o["id"].get<int>(), d.id);
      EXPECT_EQ(o["hamming"].get<int>(), d.hamming);
      EXPECT_EQ(o["margin"].get<float>(), d.margin);  // the stored binary32, exactly
      for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(o["corners"][c][0].get<double>(), d.corners_px[size_t(c)].x);
        EXPECT_EQ(o["corners"][c][1].get<double>(), d.corners_px[size_t(c)].y);
      }
      ++detections;
    }
  }
  EXPECT_GT(roi, 30) << "the tracker switched to regions after its first frames";
  EXPECT_GT(detections, 40 * 5);
  std::filesystem::remove_all(dir);
}

// Once the static camera pose is held, the line says so instead of "table 0.0 tags".
TEST(TrackCli, TheConsoleLineSaysHeldForAHeldCameraPose) {
  Output r = RunKobito("track --source track:" + kDemoTrack);
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text,
      std::regex(R"(frames/s \| table held(, checked: +\d+\.\d tags, \d+\.\d\d px)? \| can )")))
      << r.text;
  EXPECT_EQ(r.text.find("table  0.0 tags"), std::string::npos) << r.text;
}

// A table tag seen twice in every frame and a can tag three times in one: one warning each.
TEST(TrackCli, ALayoutTagSeenMoreThanOnceInAFrameIsWarnedAboutOnceWithItsCount) {
  auto track = tr::ReadTagTrack(kDemoTrack);
  ASSERT_TRUE(track) << track.error().message();
  auto recorded = [&](const std::string& name) {
    return *std::ranges::find(track->header.layouts, name, &TagLayout::name);
  };
  const TagLayout table = recorded("table"), can = recorded("can");
  const int table_id = table.tags[0].id;
  const auto dir = TempDir();
  const auto file = dir / "twice.ktt";
  {
    auto writer = tr::TagTrackWriter::Create(file, track->header);
    ASSERT_TRUE(writer) << writer.error().message();
    bool can_done = false;
    for (tr::TagTrackFrame f : track->frames) {
      std::vector<tr::TagDetection> extra;
      for (const tr::TagDetection& d : f.detections) {
        tr::TagDetection copy = d;
        for (auto& c : copy.corners_px) c.x += 200;  // elsewhere in the image
        if (d.id == table_id) extra.push_back(copy);
        if (!can_done && can.Find(d.id)) {  // twice more
          extra.insert(extra.end(), 2, copy);
          can_done = true;
        }
      }
      f.detections.insert(f.detections.end(), extra.begin(), extra.end());
      ASSERT_TRUE(writer->Append(f));
    }
  }
  Output r = RunKobito("track --source track:" + file.string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  const std::regex table_warning("warn .*tag " + std::to_string(table_id) +
                                 " of the table layout seen 2 times in frame \\d+: a tag printed "
                                 "twice, or another object with the same id in view\\?");
  EXPECT_EQ(std::distance(std::sregex_iterator(r.text.begin(), r.text.end(), table_warning),
                          std::sregex_iterator()),
            1)
      << r.text;
  EXPECT_TRUE(std::regex_search(r.text, std::regex("tag \\d+ of the can layout seen 3 times")))
      << r.text;
  std::filesystem::remove_all(dir);
}

// The pose log of `kobito track --source synthetic` with `config` (empty: the default), but for
// the stamps, which come from the clock.
std::vector<std::string> SyntheticPoses(const std::filesystem::path& dir, const std::string& config,
                                        const std::string& name) {
  const auto out = dir / (name + ".jsonl");
  Output r = RunKobito(TrackArgs("--source synthetic --frames 40 --out " + out.string() +
                                     (config.empty() ? "" : " --config " + config),
                                 dir));
  EXPECT_EQ(r.exit_code, 0) << r.text;
  std::vector<std::string> lines = Lines(out);
  for (std::string& line : lines)
    line = std::regex_replace(line, std::regex(R"("stamp_ns": \d+)"), "");
  EXPECT_EQ(lines.size(), 40u) << name;
  return lines;
}

// A user's folder: their camera and layout files (copies of the defaults') and `tracking` naming
// them.
std::filesystem::path UserFolder(const std::string& tracking) {
  const auto dir = TempDir() / "user";
  std::filesystem::create_directories(dir);
  const auto data = kobito::DefaultDataDir() / "tracking";
  std::filesystem::copy_file(data / "camera.toml", dir / "cam.toml",
                             std::filesystem::copy_options::overwrite_existing);
  for (const char* f : {"table_tags.toml", "can_tags.toml"})
    std::filesystem::copy_file(data / f, dir / f,
                               std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir / "tracking.toml") << tracking;
  return dir;
}

TEST(TrackCli, AFourLineConfigTracksLikeTheFullDefaultAndPrintsItsEffectiveConfig) {
  const auto dir = TempDir();
  const auto user = UserFolder(
      "# mine\ncamera = \"cam.toml\"\ntable_layout = \"table_tags.toml\"\n"
      "can_layout = \"can_tags.toml\"\n");
  const auto full = SyntheticPoses(dir, "", "full");
  const auto mine = SyntheticPoses(dir, (user / "tracking.toml").string(), "mine");
  ASSERT_EQ(mine.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) EXPECT_EQ(mine[i], full[i]) << "line " << i;

  Output printed = RunKobito("track --print-config --config " + (user / "tracking.toml").string());
  ASSERT_EQ(printed.exit_code, 0) << printed.text;
  EXPECT_TRUE(printed.text.starts_with("camera = \"" + (user / "cam.toml").string() + "\"\n"))
      << printed.text;
  EXPECT_NE(printed.text.find("\n[detector]\n"), std::string::npos) << printed.text;
  EXPECT_NE(printed.text.find("camera_mode = \"static\""), std::string::npos) << printed.text;
  std::ofstream(dir / "printed.toml") << printed.text;
  Output again = RunKobito("track --print-config --config " + (dir / "printed.toml").string());
  ASSERT_EQ(again.exit_code, 0) << again.text;
  EXPECT_EQ(again.text, printed.text);

  std::ofstream(user / "tracking.toml", std::ios::app) << "\n[roi]\nmargn_px = 30\n";
  Output typo = RunKobito("track --print-config --config " + (user / "tracking.toml").string());
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(typo.text, "kobito track: " + (user / "tracking.toml").string() +
                           ":7: roi.margn_px: unknown field (misspelt, or not used by this "
                           "version)\n");
  Output no_source = RunKobito("track --frames 3");
  EXPECT_EQ(no_source.exit_code, 2);
  EXPECT_EQ(no_source.text, "kobito track: --source is required\n");
  std::filesystem::remove_all(dir);
}

TEST(TrackCli, AnAprilTagRosBundleImportsAndTracksLikeTheHandWrittenLayout) {
  const auto dir = TempDir();
  auto can = kobito::tracking::LoadTagLayout(kobito::DefaultDataDir() / "tracking/can_tags.toml");
  ASSERT_TRUE(can) << can.error().message();
  std::ofstream(dir / "tags.yaml") << kobito::tracking::AprilTagRosYaml(*can, "can");
  const auto user = UserFolder("can_layout = \"imported.toml\"\n");
  Output r = RunKobito("tags import --from apriltag_ros " + (dir / "tags.yaml").string() +
                       " --out " + (user / "imported.toml").string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_EQ(r.text, "can layout: 5 tags of tag36h11 (ids 0, 1, 2, 3, 4)\nwrote " +
                        (user / "imported.toml").string() + "\n");
  auto imported = kobito::tracking::LoadTagLayout(user / "imported.toml");
  ASSERT_TRUE(imported) << imported.error().message();
  for (size_t i = 0; i < can->tags.size(); ++i) {
    EXPECT_LT(glm::length(imported->tags[i].T_object_tag.p - can->tags[i].T_object_tag.p), 1e-9);
    const glm::dquat a = imported->tags[i].T_object_tag.q, b = can->tags[i].T_object_tag.q;
    EXPECT_NEAR(std::abs(glm::dot(a, b)), 1.0, 1e-9) << i;
  }
  const auto full = SyntheticPoses(dir, "", "full");
  const auto mine = SyntheticPoses(dir, (user / "tracking.toml").string(), "imported");
  ASSERT_EQ(mine.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) EXPECT_EQ(mine[i], full[i]) << "line " << i;

  std::ofstream(dir / "bad.yaml")
      << "tag_bundles: [{name: can, layout: [{id: 0, size: 0.06, qw: x}]}]\n";
  Output bad = RunKobito("tags import --from apriltag_ros " + (dir / "bad.yaml").string() +
                         " --out " + (dir / "bad.toml").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.text, "kobito tags import: " + (dir / "bad.yaml").string() +
                          ":1: tag_bundles[0].layout[0].qw: expected a finite number, found 'x'\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.toml"));
  std::filesystem::remove_all(dir);
}

}  // namespace
