// Issue 14's signals and power cuts as an operator meets them. Ctrl-C (SIGINT) or a systemd stop
// (SIGTERM) of a long command while it writes ends it at its next tick, frame or run with exit
// 128 + the signal, and what it wrote is finished: no .partial left, the state log and pose log
// valid JSON to their last line, the tag track read to its last record without a warning. kill -9
// of a recording demo at random moments leaves a tag track that replays, or no track at all.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <thread>

#include "../run_kobito.hpp"
#include "cli_fixture.hpp"
#include "kobito/tracking/tag_track.hpp"

extern char** environ;

namespace kobito {
namespace {

namespace fs = std::filesystem;
using test_support::kTrack;
using test_support::Output;
using test_support::RunKobito;
using test_support::Temp;

// `kobito ARGS` as a child process, its stdout and stderr into a file.
class Child {
 public:
  Child(const std::vector<std::string>& args, fs::path log) : log_(std::move(log)) {
    std::vector<std::string> words = {KOBITO_EXE};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, 1, 2);
    EXPECT_EQ(posix_spawn(&pid_, KOBITO_EXE, &files, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&files);
  }
  ~Child() {
    if (pid_ > 0) Signal(SIGKILL), Wait();
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  void Signal(int signal) const { ::kill(pid_, signal); }
  bool Running() const {
    siginfo_t info{};
    return ::waitid(P_PID, id_t(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
  }
  // The exit code; 1000 + the signal when a signal ended the process instead.
  int Wait() {
    int status = 0;
    ::waitpid(std::exchange(pid_, -1), &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
  }
  std::string Text() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

 private:
  fs::path log_;
  pid_t pid_ = -1;
};

// Waits (at most two minutes: the debug build under load starts slowly) until `ready`, while
// the child runs.
bool WaitFor(const Child& child, const std::function<bool()>& ready) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (std::chrono::steady_clock::now() < until && child.Running()) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ready();
}

std::uintmax_t Size(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

// A fresh, empty folder for one test.
fs::path Folder(const std::string& name) {
  const fs::path dir = Temp(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The files under `dir` whose name ends in ".partial".
std::vector<std::string> Partials(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().string().ends_with(".partial")) found.push_back(e.path().string());
  return found;
}

// The lines of a JSON Lines file, each parsed (a line that is not JSON fails the test); the file
// ends with a newline.
size_t JsonLines(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(text.ends_with('\n')) << file;
  size_t lines = 0;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line); ++lines)
    EXPECT_TRUE(nlohmann::json::accept(line)) << file << " line " << lines + 1 << ": " << line;
  return lines;
}

std::string Read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The number the first group of `pattern` finds in `text`; -1 without a match.
long long Find(const std::string& text, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(text, m, std::regex(pattern)) ? std::stoll(m[1]) : -1;
}

TEST(Signals, SimStopsAtATickAndFinishesItsStateLog) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const fs::path dir = Folder("sig_sim");
    const fs::path out = dir / "push.jsonl";
    Child sim({"sim", "--scenario", "push", "--seconds", "3600", "--out", out.string()},
              dir / "console.txt");
    ASSERT_TRUE(WaitFor(sim, [&] { return Size(out.string() + ".partial") > 64 * 1024; }))
        << sim.Text();
    sim.Signal(signal);
    EXPECT_EQ(sim.Wait(), 128 + signal) << sim.Text();
    const std::string text = sim.Text();
    const long long ticks =
        Find(text, "the state log .*push\\.jsonl ends after tick (\\d+) of 216000");
    ASSERT_GT(ticks, 0) << text;
    EXPECT_NE(text.find(signal == SIGINT ? "stopped by SIGINT" : "stopped by SIGTERM"),
              std::string::npos)
        << text;
    EXPECT_EQ(JsonLines(out), size_t(1 + ticks));  // the header and every tick run
    EXPECT_TRUE(Partials(dir).empty());
  }
}

TEST(Signals, DemoStopsAtAFrameAndItsTrackReplaysToItsStateLog) {
  const fs::path dir = Folder("sig_demo");
  const fs::path track = dir / "run.ktt", log = dir / "state.jsonl";
  Child demo(
      {"demo", "--headless", "--seconds", "600", "--record", track.string(), "--out", log.string()},
      dir / "console.txt");
  ASSERT_TRUE(WaitFor(demo, [&] { return Size(track) > 20 * 1024; })) << demo.Text();
  demo.Signal(SIGINT);
  EXPECT_EQ(demo.Wait(), 130) << demo.Text();
  EXPECT_NE(demo.Text().find("kobito demo: stopped by SIGINT; its outputs end at the last frame"),
            std::string::npos)
      << demo.Text();
  EXPECT_TRUE(Partials(dir).empty());
  auto recorded = tracking::ReadTagTrack(track);
  ASSERT_TRUE(recorded) << recorded.error().message();
  EXPECT_FALSE(recorded->warning) << *recorded->warning;  // ends at a whole record
  EXPECT_GT(JsonLines(log), 1u);
  // The replay of the track is the live run: its state log the same bytes.
  Output replay =
      RunKobito("replay " + track.string() + " --headless --out " + (dir / "replay").string());
  ASSERT_EQ(replay.exit_code, 0) << replay.text;
  EXPECT_NE(replay.text.find("replay: " + std::to_string(recorded->frames.size()) + " frames"),
            std::string::npos)
      << replay.text;
  EXPECT_EQ(Read(dir / "replay" / "state.jsonl"), Read(log));
}

TEST(Signals, TrackStopsAtAFrameWithAWholePoseLogAndTrack) {
  const fs::path dir = Folder("sig_track");
  const fs::path track = dir / "run.ktt", poses = dir / "poses.jsonl";
  Child run({"track", "--source", "synthetic", "--frames", "100000", "--record", track.string(),
             "--out", poses.string()},
            dir / "console.txt");
  ASSERT_TRUE(WaitFor(run, [&] { return Size(track) > 20 * 1024; })) << run.Text();
  run.Signal(SIGTERM);
  EXPECT_EQ(run.Wait(), 143) << run.Text();
  EXPECT_TRUE(Partials(dir).empty());
  auto recorded = tracking::ReadTagTrack(track);
  ASSERT_TRUE(recorded) << recorded.error().message();
  EXPECT_FALSE(recorded->warning) << *recorded->warning;
  EXPECT_EQ(JsonLines(poses), recorded->frames.size());  // a pose line per recorded frame
  EXPECT_NE(run.Text().find(std::to_string(recorded->frames.size()) + " frames in"),
            std::string::npos)
      << run.Text();
}

TEST(Signals, ReplayStopsAtAFrameWithItsStateLogAndSummary) {
  // The committed 10 s track ten times over (frames and stamps carried on): long enough to stop.
  auto source = tracking::ReadTagTrack(kTrack);
  ASSERT_TRUE(source) << source.error().message();
  const fs::path dir = Folder("sig_replay");
  const fs::path track = dir / "long.ktt", out = dir / "out";
  {
    auto writer = tracking::TagTrackWriter::Create(track, source->header);
    ASSERT_TRUE(writer) << writer.error().message();
    const auto& frames = source->frames;
    const std::int64_t frame_step = frames.back().frame - frames.front().frame + 1;
    const StampNs stamp_step = frames.back().stamp_ns - frames.front().stamp_ns + 33'333'333;
    for (int lap = 0; lap < 10; ++lap)
      for (tracking::TagTrackFrame f : frames) {
        f.frame += lap * frame_step;
        f.stamp_ns += lap * stamp_step;
        ASSERT_TRUE(writer->Append(f));
      }
  }
  const size_t total = source->frames.size() * 10;
  Child replay({"replay", track.string(), "--headless", "--out", out.string()},
               dir / "console.txt");
  ASSERT_TRUE(WaitFor(replay, [&] { return Size(out / "state.jsonl.partial") > 256 * 1024; }))
      << replay.Text();
  replay.Signal(SIGINT);
  EXPECT_EQ(replay.Wait(), 130) << replay.Text();
  const long long frames =
      Find(replay.Text(), "stopped by SIGINT; its outputs hold the first (\\d+) of " +
                              std::to_string(total) + " frames");
  ASSERT_GT(frames, 0) << replay.Text();
  EXPECT_LT(frames, (long long)total);
  EXPECT_TRUE(Partials(dir).empty());
  EXPECT_GT(JsonLines(out / "state.jsonl"), 1u);
  const auto summary = nlohmann::json::parse(Read(out / "summary.json"));
  EXPECT_EQ(summary["frames"].get<long long>(), frames);
}

TEST(Signals, ExperimentStopsAfterARunWithWholeStateLogs) {
  const fs::path dir = Folder("sig_experiment");
  Child experiment({"experiment", "forces", "--no-sheets", "--out", dir.string()},
                   Temp("sig_experiment_console.txt"));
  auto logs = [&] {
    size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir / "runs", ec))
      n += e.path().extension() == ".jsonl";
    return n;
  };
  ASSERT_TRUE(WaitFor(experiment, [&] { return logs() >= 2; })) << experiment.Text();
  experiment.Signal(SIGTERM);
  EXPECT_EQ(experiment.Wait(), 143) << experiment.Text();
  const long long runs =
      Find(experiment.Text(), "stopped by SIGTERM; the state logs of (\\d+) of \\d+ runs are in");
  EXPECT_EQ(runs, (long long)logs()) << experiment.Text();
  EXPECT_TRUE(Partials(dir).empty());
  for (const auto& e : fs::directory_iterator(dir / "runs")) EXPECT_GT(JsonLines(e.path()), 1u);
  EXPECT_FALSE(fs::exists(dir / "runs.csv"));
}

// The records of a tag track that are whole (their length fits in the file), counted by their
// lengths alone, as a crash leaves the file.
size_t WholeRecords(const fs::path& track) {
  const std::string bytes = Read(track);
  size_t records = 0;
  for (size_t at = 12; at + 8 <= bytes.size(); ++records) {
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + at, 4);
    if (bytes.size() - at - 8 < len) break;
    at += 8 + len;
  }
  return records;
}

// kill -9 at random moments of a recording demo (scripts/kill9-check does 200): each track left
// replays to its last whole record (exit 0; a cut-off last record is a warning), and nothing else
// is left; killed before its first frame, the demo leaves no track at all.
TEST(Signals, ARecordingKilledAtRandomMomentsLeavesATrackThatReplays) {
  std::mt19937 rng(14);
  int tracks = 0, cut = 0;
  for (int kill = 0; kill < 20; ++kill) {
    const fs::path dir = Folder("kill9");
    const fs::path track = dir / "run.ktt";
    {
      Child demo({"demo", "--headless", "--seconds", "600", "--record", track.string()},
                 Temp("kill9_console.txt"));
      // Every other kill from the start (loading, the first frame), the others while recording.
      if (kill % 2 == 1) {
        ASSERT_TRUE(WaitFor(demo, [&] { return fs::exists(track); })) << demo.Text();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(
          std::uniform_int_distribution<int>(0, kill % 2 ? 1500 : 4000)(rng)));
      demo.Signal(SIGKILL);
      EXPECT_EQ(demo.Wait(), 1000 + SIGKILL) << demo.Text();
    }
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename());
    if (left.empty()) continue;  // killed before its first frame
    ASSERT_EQ(left, std::vector<std::string>{"run.ktt"}) << "kill " << kill;
    ++tracks;
    Output replay =
        RunKobito("replay " + track.string() + " --headless --out " + (dir / "replay").string());
    EXPECT_EQ(replay.exit_code, 0) << "kill " << kill << ": " << replay.text;
    cut += replay.text.find("cut off") != std::string::npos;
    // Every whole record after the header was replayed.
    EXPECT_NE(replay.text.find("replay: " + std::to_string(WholeRecords(track) - 1) + " frames"),
              std::string::npos)
        << "kill " << kill << ": " << replay.text;
  }
  EXPECT_GE(tracks, 10);  // the kills while recording at least
  RecordProperty("tracks", tracks);
  RecordProperty("cut_off", cut);
}

}  // namespace
}  // namespace kobito
