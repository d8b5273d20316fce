// `kobito sim` as a user runs it: a summary, a state log, and clear errors with exit code 2.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "../run_kobito.hpp"
#include "cli_fixture.hpp"
#include "kobito/config/data_dir.hpp"

namespace {

using kobito::test_support::CopyOfData;
using kobito::test_support::Edit;
using kobito::test_support::kTrack;
using kobito::test_support::Output;
using kobito::test_support::RunKobito;
using kobito::test_support::Temp;

TEST(Cli, SimWritesTheStateLogAndASummary) {
  const auto out = Temp("push.jsonl");
  Output r = RunKobito("sim --scenario push --seconds 2 --force --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.text;
  EXPECT_NE(r.text.find("scenario push"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("kobito 0: walked"), std::string::npos) << r.text;
  std::ifstream log(out);
  int lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  EXPECT_EQ(lines, 1 + 120);  // header + 2 s at 60 Hz
}

TEST(Cli, UnknownScenarioIsABadInput) {
  Output r = RunKobito("sim --scenario dance --out " + Temp("x.jsonl").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.text.find("unknown scenario 'dance' (known: stand, push,"), std::string::npos)
      << r.text;
}

TEST(Cli, BadDataNamesFileAndFieldAndLeavesTheOldLogAlone) {
  const auto data = Temp("data");
  std::filesystem::create_directories(data);
  for (const char* f : {"world.toml", "kobito.toml", "scenarios.toml"})
    std::filesystem::copy_file(kobito::DefaultDataDir() / f, data / f,
                               std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(data / "kobito.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(data / "kobito.toml")
      << std::regex_replace(text, std::regex("mass = 4.0"), "mass = -4.0");
  const auto out = Temp("kept.jsonl");
  std::ofstream(out) << "precious\n";
  // Even --force, which lets a good run replace it, leaves it alone when the run cannot start.
  Output r =
      RunKobito("sim --scenario push --force --data " + data.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.text.find("kobito.toml:"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("body.mass: must be > 0 and <= 1000 (got -4)"), std::string::npos)
      << r.text;
  std::ifstream kept(out);
  std::string first;
  std::getline(kept, first);
  EXPECT_EQ(first, "precious");
}

TEST(Cli, MissingArgumentsAreABadInput) {
  Output r = RunKobito("sim --scenario push");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.text.find("--out is required"), std::string::npos) << r.text;
}

TEST(Cli, CorruptTagTrackIsABadInputNamingTheRecord) {
  const auto track = Temp("corrupt.ktt");
  std::filesystem::copy_file(std::string(KOBITO_TEST_DATA_DIR) + "/replay/demo_10s.ktt", track,
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::fstream f(track, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(50000);  // inside a record in the middle of the track
    f.put('\x5a').put('\x5a').put('\x5a');
  }
  Output r =
      RunKobito("replay " + track.string() + " --headless --out " + Temp("corrupt_out").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("record"), std::string::npos) << r.text;
}

TEST(Cli, ReplayWithoutAnOutputFolderIsABadInput) {
  Output r =
      RunKobito("replay " + std::string(KOBITO_TEST_DATA_DIR) + "/replay/demo_10s.ktt --headless");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.text.find("--out is required"), std::string::npos) << r.text;
}

TEST(Cli, RunWithoutItsCameraNamesTheDeviceAndFails) {
  Output r = RunKobito("run --headless --device /dev/kobito_no_such_camera");
  EXPECT_EQ(r.exit_code, 1) << r.text;
  EXPECT_NE(r.text.find("/dev/kobito_no_such_camera: cannot open the camera: No such file"),
            std::string::npos)
      << r.text;
}

TEST(Cli, RunWithACameraSizeTheModelLacksIsABadInput) {
  const auto data = CopyOfData("size_data");
  Edit(data / "installation.toml", "size_px = [1280, 720]", "size_px = [1920, 1080]");
  Output r = RunKobito("run --headless --config " + (data / "installation.toml").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text,
      std::regex(R"(installation\.toml:\d+: camera\.size_px: 1920x1080, but the camera model)")))
      << r.text;
}

TEST(Cli, InvalidInstallationConfigNamesFileLineAndField) {
  const auto data = CopyOfData("bad_config");
  Edit(data / "installation.toml", "level = \"info\"", "level = \"chatty\"");
  Output r = RunKobito("replay " + kTrack + " --headless --config " +
                       (data / "installation.toml").string() + " --out " +
                       Temp("bad_config_out").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(std::regex_search(r.text, std::regex(R"(installation\.toml:\d+: log\.level: )")))
      << r.text;
}

TEST(Cli, UnreadableInstallationConfigIsNamed) {
  Output r = RunKobito("demo --headless --seconds 1 --config /nonexistent/installation.toml");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("/nonexistent/installation.toml"), std::string::npos) << r.text;
}

TEST(Cli, MissingModelFileIsNamed) {
  const auto data = CopyOfData("no_model");
  std::filesystem::remove(data / "models" / "kobito.gltf");
  Output r =
      RunKobito("replay " + kTrack + " --headless --config " +
                (data / "installation.toml").string() + " --out " + Temp("no_model_out").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("kobito.gltf"), std::string::npos) << r.text;
}

TEST(Cli, BadWindowSettingsAreABadInputEvenHeadless) {
  const auto data = CopyOfData("bad_window");
  Edit(data / "window.toml", "darkness = 0.5", "darkness = 1.5");
  Output r =
      RunKobito("demo --headless --seconds 0.2 --config " + (data / "installation.toml").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(std::regex_search(r.text, std::regex(R"(window\.toml:\d+: .*darkness)"))) << r.text;
}

// The installation's site calibration file (docs/installation.md): read and checked before the
// camera is opened, applied in the demo too, its warnings in the log once.
std::filesystem::path CopyOfDataWithSite(const std::string& name) {
  const auto data = CopyOfData(name);
  Edit(data / "installation.toml", "# file = \"site_calibration.toml\"",
       "file = \"site_calibration.toml\"");
  Edit(data / "installation.toml", "folder = \"~/.local/state/kobito\"", "folder = \"logs\"");
  return data;
}

TEST(Cli, RunWithASiteCalibratedAtAnotherSizeIsABadInputBeforeTheCamera) {
  const auto data = CopyOfDataWithSite("site_size");
  Edit(data / "installation.toml", "size_px = [1280, 720]", "size_px = [1920, 1080]");
  Output r = RunKobito("run --headless --device /dev/kobito_no_such_camera --config " +
                       (data / "installation.toml").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text, std::regex(R"(kobito run: .*site_calibration\.toml:\d+: camera\.image_size_px: )"
                         R"(calibrated at 1280x720 but the camera in use delivers 1920x1080)")))
      << r.text;
}

TEST(Cli, DemoWithAMissingSiteFileNamesTheConfigLine) {
  const auto data = CopyOfDataWithSite("site_missing");
  std::filesystem::remove(data / "site_calibration.toml");
  Output r =
      RunKobito("demo --headless --seconds 0.2 --config " + (data / "installation.toml").string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text, std::regex(R"(installation\.toml:\d+: calibration\.file: .*site_calibration\.toml: )"
                         R"(no such file)")))
      << r.text;
}

TEST(Cli, DemoAppliesTheSiteFileAndLogsItsStalenessOnce) {
  const auto data = CopyOfDataWithSite("site_stale");
  Edit(data / "site_calibration.toml", "max_age_days = 0", "max_age_days = 30");
  Output r =
      RunKobito("demo --headless --seconds 0.5 --config " + (data / "installation.toml").string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  std::ifstream in(data / "logs" / "kobito.log");
  const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(log.find("info  site calibration " + (data / "site_calibration.toml").string()),
            std::string::npos)
      << log;
  const std::regex stale(R"(warn  .*site_calibration\.toml:\d+: date: stale: )");
  EXPECT_EQ(
      std::distance(std::sregex_iterator(log.begin(), log.end(), stale), std::sregex_iterator()), 1)
      << log;
}

}  // namespace
