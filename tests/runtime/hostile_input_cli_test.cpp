// Issue 14's defects as a hostile user meets them: every one is a clear message and exit 2 (bad
// input, nothing run), or a run that ends; none an abort, a crash or a hang.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "../run_kobito.hpp"
#include "cli_fixture.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "temp_dir.hpp"

namespace kobito {
namespace {

using test_support::CopyOfData;
using test_support::Edit;
using test_support::FreshDir;
using test_support::kTrack;
using test_support::Output;
using test_support::RunKobito;
using test_support::Temp;

bool Has(const Output& r, const std::string& pattern) {
  return std::regex_search(r.text, std::regex(pattern));
}

// The committed demo track rewritten by `edit` (of its frames) as a new track `name`.
std::filesystem::path EditedTrack(const std::string& name,
                                  void (*edit)(std::vector<tracking::TagTrackFrame>&)) {
  auto track = tracking::ReadTagTrack(kTrack);
  EXPECT_TRUE(track) << track.error().message();
  edit(track->frames);
  const auto file = Temp(name);
  std::filesystem::remove(file);
  auto writer = tracking::TagTrackWriter::Create(file, track->header);
  EXPECT_TRUE(writer) << writer.error().message();
  for (const tracking::TagTrackFrame& f : track->frames) EXPECT_TRUE(writer->Append(f));
  return file;
}

TEST(HostileInput, WhatACommandThrowsEndsItWithExit1NamingTheCommand) {
  // Its output onto a full disk: the print that finds stdout's buffer unwritable throws. The long
  // (but valid) path fills the buffer.
  std::string file = DefaultDataDir().string() + "/";
  for (int i = 0; i < 1900; ++i) file += "./";
  file += "keyframes/walk.toml";
  const auto err = Temp("full.err");
  const int status = std::system(
      (std::string(KOBITO_EXE) + " keyframes check " + file + " >/dev/full 2>" + err.string())
          .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text,
            "kobito keyframes check: failed: cannot write to file: No space left on device\n");
}

TEST(HostileInput, ReplayOfWhatIsNotATrackFileIsRefusedBeforeReading) {
  const auto fifo = Temp("replay.fifo");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);  // opening it would block until a writer comes
  const auto big = Temp("big.ktt");
  std::ofstream(big).close();
  std::filesystem::resize_file(big, tracking::kMaxTagTrackBytes + 1);  // sparse
  const std::pair<std::string, std::string> cases[] = {
      {Temp("").string(), "is a folder, not a file"},
      {"/dev/zero", "is not a regular file \\(a FIFO, device or socket\\)"},
      {fifo.string(), "is not a regular file"},
      {big.string(), "1073741825 bytes is too large \\(at most 1024 MiB are read\\)"}};
  for (const auto& [file, what] : cases) {
    Output r = RunKobito("replay " + file + " --headless --out " + Temp("replay_out").string());
    EXPECT_EQ(r.exit_code, 2) << r.text;
    EXPECT_TRUE(Has(r, "kobito replay: " + file + ": " + what)) << r.text;
  }
  Output r = RunKobito("track --source track:/dev/zero");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito track: /dev/zero: is not a regular file")) << r.text;
  std::filesystem::remove(big);
}

TEST(HostileInput, AModelThatIsAFolderIsNamed) {
  const auto data = CopyOfData("model_folder");
  Edit(data / "keyframes" / "kobito_space.toml", "model = \"../models/kobito.gltf\"",
       "model = \".\"");
  Output r = RunKobito("replay " + kTrack + " --headless --config " +
                       (data / "installation.toml").string() + " --out " +
                       Temp("model_folder_out").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito replay: .*keyframes/\\.: cannot load glTF: .*is a folder, not a file"))
      << r.text;
}

TEST(HostileInput, ASiteFileThatIsASymlinkLoopOrANameTooLongIsNamedByTheConfigLine) {
  const auto data = CopyOfData("site_loop");
  std::filesystem::create_symlink(data / "loop.toml", data / "loop.toml");
  const std::pair<std::string, std::string> cases[] = {
      {"loop.toml", "loop\\.toml: cannot read: Too many levels of symbolic links"},
      {std::string(300, 's'), "s{300}: cannot read: File name too long"}};
  for (const auto& [name, what] : cases) {
    const auto config = data / ("installation_" + name.substr(0, 4) + ".toml");
    std::filesystem::copy_file(data / "installation.toml", config);
    Edit(config, "# file = \"site_calibration.toml\"", "file = \"" + name + "\"");
    Output r = RunKobito("demo --headless --seconds 0.1 --config " + config.string());
    EXPECT_EQ(r.exit_code, 2) << r.text;
    EXPECT_TRUE(Has(r, "installation_.*\\.toml:\\d+: calibration\\.file: .*" + what)) << r.text;
  }
  Output r = RunKobito("calibrate layout --object can --source synthetic --out " +
                       (Temp(std::string(300, 'd')) / "x.toml").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "--out .*d{300}/x\\.toml: no folder .*d{300} to write into")) << r.text;
}

TEST(HostileInput, AbsurdFocalLengthIsRefusedBeforeTheSyntheticCameraRenders) {
  const auto data = CopyOfData("focal");
  Edit(data / "tracking" / "camera.toml", "fx_px = 910.0", "fx_px = 1e308");
  Output r =
      RunKobito("demo --headless --seconds 0.1 --config " + (data / "installation.toml").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "camera\\.toml:\\d+: fx_px: .*1e\\+308")) << r.text;
}

TEST(HostileInput, SimShorterThanATickRunsOneAndAbsurdSecondsOrSeedsAreRefused) {
  const auto out = Temp("short.jsonl");
  Output r = RunKobito("sim --scenario push --seconds 0.001 --force --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.text;
  EXPECT_TRUE(Has(r, "1 ticks of")) << r.text;
  for (const char* seconds : {"nan", "1e300", "inf", "0", "-1"}) {
    r = RunKobito(std::string("sim --scenario push --seconds ") + seconds + " --out " +
                  out.string());
    EXPECT_EQ(r.exit_code, 2) << seconds << ": " << r.text;
    EXPECT_TRUE(Has(r, "--seconds: .*not a duration in seconds > 0 and at most 604800")) << r.text;
  }
  r = RunKobito("sim --scenario push --seed -1 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "--seed")) << r.text;
}

TEST(HostileInput, DemoShorterThanAFrameRunsOneAndAbsurdSecondsAreRefused) {
  Output r = RunKobito("demo --headless --no-drive --seconds 0.01");
  EXPECT_EQ(r.exit_code, 0) << r.text;
  EXPECT_TRUE(Has(r, "demo: 1 frames")) << r.text;
  for (const char* seconds : {"nan", "1e300"}) {
    r = RunKobito(std::string("demo --headless --seconds ") + seconds);
    EXPECT_EQ(r.exit_code, 2) << seconds << ": " << r.text;
    EXPECT_TRUE(Has(r, "--seconds: ")) << r.text;
  }
}

// The committed demo track's bytes.
std::vector<char> TrackBytes() {
  std::ifstream in(kTrack, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Where each record of `bytes` starts (after the 12-byte magic and version).
std::vector<size_t> RecordStarts(const std::vector<char>& bytes) {
  std::vector<size_t> starts;
  for (size_t at = 12; at + 8 <= bytes.size();) {
    starts.push_back(at);
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + at, 4);
    at += 8 + len;
  }
  return starts;
}

std::filesystem::path WriteTrack(const std::string& name, const std::vector<char>& bytes) {
  const auto file = Temp(name);
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), std::streamsize(bytes.size()));
  return file;
}

TEST(HostileInput, ReplayOfAHeaderOnlyTrackSaysThereIsNothingToReplay) {
  // The writer never leaves one (it names the file with its first frame); another program may.
  auto bytes = TrackBytes();
  bytes.resize(RecordStarts(bytes)[1]);
  const auto track = WriteTrack("header_only.ktt", bytes);
  Output r = RunKobito("replay " + track.string() + " --headless --out " +
                       Temp("header_only_out").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(
      Has(r, "header_only\\.ktt: no frames to replay \\(the track holds only its header\\)"))
      << r.text;
}

TEST(HostileInput, AStampGapOfYearsInATrackIsJumpedNotCaughtUpTickByTick) {
  const auto track = EditedTrack("gap.ktt", [](auto& frames) {
    for (size_t i = frames.size() / 2; i < frames.size(); ++i)
      frames[i].stamp_ns += std::int64_t{1'000'000'000} * 3600 * 24 * 365 * 31;
  });
  const auto out = Temp("gap_out");
  Output r = RunKobito("replay " + track.string() + " --headless --force --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.text;
  const std::regex jumped("the world jumped");
  EXPECT_EQ(std::distance(std::sregex_iterator(r.text.begin(), r.text.end(), jumped),
                          std::sregex_iterator()),
            1)
      << r.text;
  EXPECT_TRUE(Has(r,
                  "a gap of more than 1 s between frames .*: the world jumped 97761599\\d\\.\\d+ s "
                  "ahead"))
      << r.text;
}

TEST(HostileInput, CalibrateDisplayOnANegativeMonitorIsABadArgument) {
  const auto site = CopyOfData("monitor") / "site_calibration.toml";  // with what it names
  Output r = RunKobito("calibrate display --monitor -1 --site " + site.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "--monitor: Value -1 not in range 0 to 63")) << r.text;
}

TEST(HostileInput, DemoOutputsThatClashOrHaveNoFolderAreRefusedBeforeAnyWork) {
  const auto file = Temp("clash.out");
  std::filesystem::remove(file);
  Output r = RunKobito("demo --headless --seconds 0.2 --out " + file.string() + " --record " +
                       file.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito demo: --record " + file.string() +
                         ": --out names the same file; give each output its own"))
      << r.text;
  EXPECT_FALSE(std::filesystem::exists(file));
  const auto missing = Temp("no_such_folder") / "shot.png";
  r = RunKobito("demo --headless --seconds 0.2 --screenshot " + missing.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito demo: --screenshot " + missing.string() + ": no folder .*" +
                         "no_such_folder to write into"))
      << r.text;
}

// Every line of a JSON Lines file, parsed by nlohmann: a line that is not JSON fails the test.
std::vector<nlohmann::json> JsonLines(const std::filesystem::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(nlohmann::json::parse(line, nullptr, false));
    EXPECT_FALSE(lines.back().is_discarded()) << file << ":" << lines.size() << ": " << line;
  }
  return lines;
}

void ReplaceAll(const std::filesystem::path& file, const std::string& from, const std::string& to) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  std::ofstream(file) << text;
}

// A scenario named we"ird\name (a legal TOML key) and a keyframe set named with a quote, a
// backslash and an umlaut broke the state log's header and every line; now each line is JSON
// holding the names as written.
TEST(HostileInput, NamesWithQuotesAndBackslashesGiveValidJsonLines) {
  const auto data = CopyOfData("names");
  std::ofstream(data / "scenarios.toml", std::ios::app)
      << "\n[\"we\\\"ird\\\\name\"]\ndescription = \"a name to escape\"\nseconds = 1.0\n"
         "kobito = [{ p_m = [0.0, 0.0, 0.0], yaw_deg = 0.0, behaviour = \"stand\" }]\n";
  const std::string set = "wa\"lk \\ f\xC3\xBCr";
  ReplaceAll(data / "keyframes" / "walk.toml", "name = \"walk\"",
             "name = \"wa\\\"lk \\\\ f\xC3\xBCr\"");
  ReplaceAll(data / "keyframes" / "kobito.toml", "\"walk\"", "\"wa\\\"lk \\\\ f\xC3\xBCr\"");
  const auto out = FreshDir("names") / "names.jsonl";
  Output r = RunKobito("sim --scenario 'we\"ird\\name' --seconds 0.5 --data " + data.string() +
                       " --force --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  const auto lines = JsonLines(out);
  ASSERT_EQ(lines.size(), 31u);
  EXPECT_EQ(lines[0]["scenario"], "we\"ird\\name");
  for (size_t i = 1; i < lines.size(); ++i) EXPECT_EQ(lines[i]["kobitos"][0]["set"], set) << i;
}

// The state log's header writes the seed as an integer every JSON reader takes; --count means
// something only to a crowd.
TEST(HostileInput, SeedsOutsideTheirRangeAndCountOutsideACrowdAreRefused) {
  const auto out = FreshDir("seed") / "seed.jsonl";
  for (const char* seed : {"-1", "9223372036854775808", "18446744073709551616", "1.5", "1e3"}) {
    Output r = RunKobito(std::string("sim --scenario push --seconds 0.1 --seed ") + seed +
                         " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << seed << ": " << r.text;
    EXPECT_TRUE(Has(r, std::string("--seed: ") + seed +
                           " is not a seed: a whole number from 0 to 9223372036854775807"))
        << r.text;
  }
  Output r = RunKobito("experiment forces --no-sheets --seed 18446744073709551616 --out " +
                       Temp("seed_forces").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "--seed: 18446744073709551616 is not a seed")) << r.text;
  r = RunKobito("sim --scenario push --seconds 0.1 --seed 9223372036854775807 --force --out " +
                out.string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_EQ(JsonLines(out).at(0)["seed"].get<std::uint64_t>(), 9223372036854775807u);
  r = RunKobito("sim --scenario trio --count 5 --force --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito sim: --count: scenario trio is not a crowd")) << r.text;
  r = RunKobito("sim --scenario crowd --count 5 --seconds 0.1 --force --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.text;
  EXPECT_EQ(JsonLines(out).at(0)["kobitos"], 5);
}

TEST(HostileInput, RunChecksItsSecondsAndOutputsBeforeOpeningTheCamera) {
  Output r = RunKobito("run --headless --device /dev/kobito_no_such_camera --seconds nan");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "--seconds: nan is not a duration")) << r.text;
  const auto file = Temp("run_clash.out");
  r = RunKobito("run --headless --device /dev/kobito_no_such_camera --out " + file.string() +
                " --record " + file.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito run: --record .*: --out names the same file")) << r.text;
}

TEST(HostileInput, AGarbageLengthInsideATrackIsAnErrorAndACutTailAWarning) {
  const auto good = TrackBytes();
  const auto starts = RecordStarts(good);
  auto bytes = good;
  const std::uint32_t garbage = 0x00abcdef;  // plausible (< 16 MiB), past the end of the file
  std::memcpy(bytes.data() + starts[5], &garbage, 4);
  const auto bad = WriteTrack("garbage_length.ktt", bytes);
  const std::string where = bad.string() + ": record 5 \\(byte " + std::to_string(starts[5]) +
                            "\\): length 11259375 does not fit the record's \\d+ detections";
  Output r =
      RunKobito("replay " + bad.string() + " --headless --out " + Temp("garbage_out").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito replay: " + where)) << r.text;
  r = RunKobito("track --source track:" + bad.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "kobito track: " + where)) << r.text;

  bytes = good;
  bytes.resize(bytes.size() - 10);  // the last record cut, as a crash while recording leaves it
  const auto cut = WriteTrack("cut_tail.ktt", bytes);
  const auto out = FreshDir("cut_tail_out");
  r = RunKobito("replay " + cut.string() + " --headless --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.text;
  EXPECT_TRUE(Has(r, "kobito replay: warning: .*cut_tail\\.ktt: record " +
                         std::to_string(starts.size() - 1) + " .*cut off after"))
      << r.text;
  EXPECT_TRUE(Has(r, "replay: " + std::to_string(starts.size() - 2) + " frames")) << r.text;
}

TEST(HostileInput, ATrackHeaderWithATagInBothLayoutsIsRefused) {
  auto track = tracking::ReadTagTrack(kTrack);
  ASSERT_TRUE(track) << track.error().message();
  const int id = track->header.layouts[0].tags[0].id;
  track->header.layouts[1].tags[0].id = id;
  const auto file = Temp("both_layouts.ktt");
  std::filesystem::remove(file);
  {
    auto writer = tracking::TagTrackWriter::Create(file, track->header);
    ASSERT_TRUE(writer) << writer.error().message();
    ASSERT_TRUE(writer->Append(track->frames.front()));
  }
  Output r =
      RunKobito("replay " + file.string() + " --headless --out " + Temp("both_out").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "both_layouts\\.ktt: record 0 \\(byte 12\\): tag " + std::to_string(id) +
                         " is in both the table and the can layout"))
      << r.text;
}

TEST(HostileInput, CalibrateActuatorOutputsAreCheckedBeforeTheStageIsDriven) {
  const auto folder = Temp("actuator_folder");
  std::filesystem::create_directories(folder);
  const auto missing = Temp("no_such_actuator_folder") / "site.toml";
  const std::pair<std::filesystem::path, std::string> cases[] = {
      {folder, "is a folder; give a file name"},
      {missing, "no folder .*no_such_actuator_folder to write into"}};
  for (const auto& [out, what] : cases) {
    Output r = RunKobito("calibrate actuator --device sim --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << r.text;
    EXPECT_TRUE(Has(r, "^kobito calibrate actuator: --out " + out.string() + ": " + what + "\n$"))
        << r.text;  // the only line: nothing was driven
  }
  EXPECT_TRUE(std::filesystem::is_empty(folder));
  EXPECT_FALSE(std::filesystem::exists(missing.parent_path()));
}

TEST(HostileInput, ReplayOutputsAreCheckedBeforeAnyWork) {
  const auto file = Temp("replay_out_file");
  std::ofstream(file) << "precious\n";
  Output r = RunKobito("replay " + kTrack + " --headless --out " + file.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "^kobito replay: --out " + file.string() + ": is a file; give a folder\n$"))
      << r.text;
  const auto dir = Temp("replay_out_holds_a_folder");
  std::filesystem::create_directories(dir / "state.jsonl");
  r = RunKobito("replay " + kTrack + " --headless --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(Has(r, "^kobito replay: --out " + (dir / "state.jsonl").string() +
                         ": is a folder; give a file name\n$"))
      << r.text;
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
}

}  // namespace
}  // namespace kobito
