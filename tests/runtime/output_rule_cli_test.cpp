// The one rule for every command's output files (README "Commands"): an existing output is
// refused before any work (exit 2, naming the option and the path) and left byte for byte as it
// was; with --force it is replaced, and no .partial is left beside it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../run_kobito.hpp"
#include "cli_fixture.hpp"
#include "small_experiment.hpp"
#include "temp_dir.hpp"

namespace kobito {
namespace {

using test_support::FreshDir;
using test_support::kTrack;
using test_support::Output;
using test_support::RunKobito;

constexpr char kPrecious[] = "the user's own file\n";

std::string Read(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void Plant(const std::filesystem::path& f) {
  std::filesystem::create_directories(f.parent_path());
  std::ofstream(f, std::ios::binary) << kPrecious;
}

// `args` (naming `file` as `option`) is refused while `file` exists, and `file` keeps its bytes;
// with --force the command replaces it. Returns the --force run.
Output RefusedThenForced(const std::string& command, const std::string& args,
                         const std::string& option, const std::filesystem::path& file,
                         const std::string& env = "") {
  Plant(file);
  const Output refused = RunKobito(args, env);
  EXPECT_EQ(refused.exit_code, 2) << refused.text;
  EXPECT_NE(refused.text.find("kobito " + command + ": " + option + " " + file.string() +
                              ": already exists; use --force to replace it\n"),
            std::string::npos)
      << refused.text;
  EXPECT_EQ(Read(file), kPrecious) << file;
  const Output forced = RunKobito(args + " --force", env);
  EXPECT_EQ(forced.exit_code, 0) << forced.text;
  EXPECT_NE(Read(file), kPrecious) << file;
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".partial")) << file;
  return forced;
}

TEST(OutputRule, TrackRefusesEachExistingOutputAndReplacesItWithForce) {
  const auto dir = FreshDir("track");
  const std::string args = "track --source track:" + kTrack + " --frames 20 --out " +
                           (dir / "poses.jsonl").string() + " --detections " +
                           (dir / "detections.jsonl").string();
  RefusedThenForced("track", args, "--out", dir / "poses.jsonl");
  EXPECT_TRUE(Read(dir / "poses.jsonl").starts_with(R"({"t": 0, "frame": 0, )"));
  std::filesystem::remove(dir / "poses.jsonl");
  RefusedThenForced("track", args, "--detections", dir / "detections.jsonl");
  EXPECT_TRUE(Read(dir / "detections.jsonl").starts_with(R"({"t": 0, "frame": 0, )"));
  // A recording replaced with --force is a whole track: its replay has the frames recorded.
  std::filesystem::remove(dir / "poses.jsonl");
  std::filesystem::remove(dir / "detections.jsonl");
  RefusedThenForced("track",
                    "track --source synthetic --frames 3 --record " + (dir / "run.ktt").string(),
                    "--record", dir / "run.ktt");
  const Output replay = RunKobito("track --source track:" + (dir / "run.ktt").string());
  EXPECT_EQ(replay.exit_code, 0) << replay.text;
  EXPECT_NE(replay.text.find("3 frames in"), std::string::npos) << replay.text;
  // Recorded in place and renamed over the old file at its first frame: nothing else is left.
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"run.ktt"});
}

TEST(OutputRule, DemoRefusesAnExistingStateLogAndReplacesItWithForce) {
  const auto dir = FreshDir("demo");
  const auto log = dir / "state.jsonl";
  RefusedThenForced("demo", "demo --headless --no-drive --seconds 0.2 --out " + log.string(),
                    "--out", log);
  EXPECT_TRUE(Read(log).starts_with("{")) << Read(log);
}

TEST(OutputRule, SimRefusesAnExistingStateLogAndReplacesItWithForce) {
  const auto dir = FreshDir("sim");
  const auto log = dir / "push.jsonl";
  RefusedThenForced("sim", "sim --scenario push --seconds 0.5 --out " + log.string(), "--out", log);
  EXPECT_TRUE(Read(log).starts_with("{")) << Read(log);
}

TEST(OutputRule, ReplayRefusesTheFilesItWouldWriteIntoItsFolder) {
  const auto dir = FreshDir("replay");
  const std::string args = "replay " + kTrack + " --headless --out " + dir.string();
  RefusedThenForced("replay", args, "--out", dir / "summary.json");
  EXPECT_NE(Read(dir / "summary.json").find("\"frames\": 300"), std::string::npos);
  // The same folder again: the state log written the first time is now refused too.
  const Output again = RunKobito(args);
  EXPECT_EQ(again.exit_code, 2) << again.text;
  EXPECT_NE(again.text.find("--out " + (dir / "state.jsonl").string() + ": already exists"),
            std::string::npos)
      << again.text;
}

TEST(OutputRule, CalibrateLayoutRefusesAnExistingLayoutAndReplacesItWithForce) {
  const auto dir = FreshDir("layout");
  const auto out = dir / "can_tags.toml";
  RefusedThenForced(
      "calibrate layout",
      "calibrate layout --object can --source synthetic --frames 12 --out " + out.string(), "--out",
      out);
  EXPECT_NE(Read(out).find("[[tag]]"), std::string::npos) << Read(out);
}

TEST(OutputRule, CalibrateActuatorRefusesAFileThatHasAnActuatorSection) {
  const auto dir = FreshDir("actuator");
  const auto site = dir / "site.toml";
  const std::string text = "version = 1\n\n[actuator]\np = [0, 0, 0]\nq = [1, 0, 0, 0]\n";
  std::ofstream(site) << text;
  const Output r = RunKobito("calibrate actuator --device sim --out " + site.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("kobito calibrate actuator: --out " + site.string() +
                        ": already has an [actuator] section; use --force to replace it"),
            std::string::npos)
      << r.text;
  EXPECT_EQ(Read(site), text);
}

TEST(OutputRule, ExperimentRefusesAnEarlierExperimentsFilesAndReplacesThemWithForce) {
  const auto data = test_support::SmallExperimentData(), dir = FreshDir("experiment");
  const std::string args =
      "experiment forces --no-sheets --data " + data.string() + " --out " + dir.string();
  RefusedThenForced("experiment forces", args, "--out", dir / "runs.csv");
  EXPECT_TRUE(Read(dir / "runs.csv").starts_with("id,kind,"));
  RefusedThenForced("experiment observe",
                    "experiment observe --data " + data.string() + " --runs " + dir.string(),
                    "--runs", dir / "observe.json");
}

TEST(OutputRule, TagsPrintRefusesAnExistingSheetAndReplacesItWithForce) {
  const auto dir = FreshDir("tags");
  RefusedThenForced("tags print", "tags print --what can --dpi 50 --out " + dir.string(), "--out",
                    dir / "can_tags.pdf");
  EXPECT_TRUE(Read(dir / "can_tags.pdf").starts_with("%PDF"));
}

TEST(OutputRule, ForceIsInEveryWritingCommandsHelp) {
  for (const char* command :
       {"track", "demo", "run", "sim", "replay", "experiment forces", "experiment observe",
        "tags print", "calibrate camera", "calibrate layout", "calibrate actuator"}) {
    const Output r = RunKobito(std::string(command) + " --help");
    EXPECT_EQ(r.exit_code, 0) << command << ": " << r.text;
    EXPECT_TRUE(std::regex_search(r.text, std::regex("--force +Replace existing output files")))
        << command << ": " << r.text;
  }
}

}  // namespace
}  // namespace kobito
