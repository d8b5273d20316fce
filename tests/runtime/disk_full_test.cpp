// A full disk (docs/installation.md, "A full disk"; docs/faults.md, disk-full): the running demo
// goes on, says so once per file when the disk fills and once when it has room again, drops whole
// records (the state log stays valid JSON Lines with a gap of ticks, the tag track replays), and
// its summary names the loss, exit 0. A batch command on a real full disk (a small tmpfs, root
// only) fails, exit 1, naming the file and the reason, and leaves nothing under the output's name.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "../run_kobito.hpp"
#include "temp_dir.hpp"

namespace kobito::runtime {
namespace {

using test_support::FreshDir;
using test_support::RunKobito;

std::string Read(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The disk full from 3 s to 7 s of a 10 s demo (30 frames/s, 60 ticks/s): frames 90 to 209 are
// not written to the track nor the state log; tried again once a second, at frame 210 the disk
// has room again.
TEST(DiskFull, TheDemoGoesOnDropsWholeRecordsAndResumesWhenThereIsRoom) {
  const auto home = FreshDir("home");
  const auto state = home / "state.jsonl", track = home / "track.ktt";
  const auto run = RunKobito(
      fmt::format(
          "demo --headless --seconds 10 --out {} --record {} --faults 'disk-full:at=3s,for=4s'",
          state.string(), track.string()),
      "HOME=" + home.string());
  ASSERT_EQ(run.exit_code, 0) << run.text;
  for (const auto& file : {track, state}) {
    const std::string full = fmt::format(
        "disk full: {}: records from frame 90 are not written; retrying", file.string());
    EXPECT_EQ(Count(run.text, full), 1) << full << "\n" << run.text;
    const std::string again = fmt::format(
        "disk space again: {}: written again from frame 210 on; 120 frames were lost (90 to 209)",
        file.string());
    EXPECT_EQ(Count(run.text, again), 1) << again << "\n" << run.text;
    EXPECT_EQ(Count(run.text, "disk full: " + file.string()), 1) << run.text;
  }
  const auto log_file = home / ".local/state/kobito/kobito.log";
  EXPECT_EQ(Count(run.text, "kobito: disk full: " + log_file.string() + ": log lines from "), 1)
      << run.text;
  EXPECT_NE(run.text.find("demo: 300 frames,"), std::string::npos) << run.text;
  EXPECT_TRUE(std::regex_search(run.text,
                                std::regex("not written, the disk was full: 120 frames of "
                                           "track.ktt, 120 frames of state.jsonl, [0-9]+ lines of "
                                           "kobito.log")))
      << run.text;
  EXPECT_NE(run.text.find("faults injected/recovered: disk-full 1/1"), std::string::npos)
      << run.text;
  EXPECT_NE(run.text.find("fault recovered: disk-full at 7.00 s, 4.00 s after it was injected: "
                          "written to the disk again (1 of 1)"),
            std::string::npos)
      << run.text;
  // The log file lacks the lines of the outage (its retries keep the wall clock: the debug build
  // takes far longer than a second for the outage's 4 s) and says how many.
  const std::string log = Read(log_file);
  EXPECT_TRUE(std::regex_search(
      log, std::regex("disk space again: .*kobito.log: [0-9]+ log lines were not written to it")))
      << log;
  EXPECT_EQ(log.find("records from frame 90 are not written"), std::string::npos) << log;

  // Every line of the state log is a whole JSON object; the ticks run on but for one gap of the
  // outage's frames: ticks 180 to 419 (frame 90 at 3 s brings ticks 180 and 181, ...).
  std::ifstream in(state);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(nlohmann::json::parse(line)["format"], "kobito-state-log");
  std::vector<std::int64_t> ticks;
  while (std::getline(in, line)) {
    const auto json = nlohmann::json::parse(line, nullptr, false);
    ASSERT_FALSE(json.is_discarded()) << "not JSON: " << line;
    ticks.push_back(json["frame"].get<std::int64_t>());
  }
  ASSERT_FALSE(ticks.empty());
  std::vector<std::pair<std::int64_t, std::int64_t>> gaps;  // last tick before, first after
  for (size_t i = 1; i < ticks.size(); ++i)
    if (ticks[i] != ticks[i - 1] + 1) gaps.emplace_back(ticks[i - 1], ticks[i]);
  ASSERT_EQ(gaps.size(), 1u) << ticks.size() << " ticks";
  EXPECT_EQ(gaps[0].second - gaps[0].first - 1, 240) << gaps[0].first << " to " << gaps[0].second;
  EXPECT_NEAR(double(gaps[0].first) / 60.0, 3.0, 0.05);

  // The tag track replays (it steps over the gap like a camera outage) with the frames outside
  // the window.
  const auto replayed = RunKobito(
      fmt::format("replay {} --headless --out {}", track.string(), (home / "replay").string()),
      "HOME=" + home.string());
  EXPECT_EQ(replayed.exit_code, 0) << replayed.text;
  const std::string summary = Read(home / "replay" / "summary.json");
  EXPECT_NE(summary.find("\"frames\": 180"), std::string::npos) << summary;
}

// A real full disk under a batch command: `kobito sim --out` onto a 64 KiB tmpfs that its state
// log outgrows. Mounting needs root (CAP_SYS_ADMIN); without it the test says so and skips.
TEST(DiskFull, ABatchCommandOnARealFullDiskFailsNamingTheFileAndLeavesNothing) {
  const auto dir = FreshDir("tmpfs");
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs (not root)";
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs: " << std::strerror(errno);
  const auto out = dir / "state.jsonl";
  const auto run =
      RunKobito(fmt::format("sim --scenario push --seconds 10 --out {}", out.string()));
  const std::vector<std::string> left = [&] {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
      names.push_back(entry.path().filename().string());
    return names;
  }();
  EXPECT_EQ(::umount2(dir.c_str(), MNT_DETACH), 0) << std::strerror(errno);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(run.exit_code, 1) << run.text;
  EXPECT_NE(run.text.find(out.string() +
                          ".partial: writing the state log failed: No space left on device"),
            std::string::npos)
      << run.text;
  EXPECT_TRUE(left.empty()) << left.front();
}

}  // namespace
}  // namespace kobito::runtime
