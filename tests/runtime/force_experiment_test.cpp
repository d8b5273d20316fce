// The force experiment (shared/METHOD.md 5.1-5.2): the classifier's rules on motions whose
// pattern is known, the grid, and `kobito experiment forces|observe` as a user runs them.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../run_kobito.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/tilt.hpp"
#include "kobito/runtime/force_experiment.hpp"
#include "small_experiment.hpp"
#include "temp_dir.hpp"

namespace kobito::runtime {
namespace {

using test_support::FreshDir;
using test_support::RunKobito;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const ExperimentDef& Def() {
  static const ExperimentDef def = [] {
    auto d = LoadExperimentDef(DefaultDataDir() / "experiment.toml");
    EXPECT_TRUE(d) << d.error().message();
    return *d;
  }();
  return def;
}

// A made-up run: standing still until the force at 0.5 s, then `motion(t)` for 3 s.
Trajectory Made(auto motion) {
  Trajectory run{.first_force_s = 0.5, .samples = {}};
  for (int i = 1; i <= 210; ++i) {
    const double t = i / 60.0;
    Sample s{.t_s = t, .posture = "normal"};
    if (t > 0.5) motion(t - 0.5, s);
    run.samples.push_back(s);
  }
  return run;
}

TEST(ForceExperiment, ClassifierNamesFallsStumblesAndTurns) {
  // Tips forward over 1 s, lies on its front: a fall whose head went forward.
  const auto fall = Made([](double t, Sample& s) {
    s.q = FromTilt({.pitch_rad = std::min(t, 1.0) * 90 * kDeg});
    s.posture = t > 0.3 ? "settle" : "balance";
  });
  MotionFeatures f = Classify(Def(), fall);
  EXPECT_EQ(f.outcome, "fell-forward");
  EXPECT_EQ(f.direction, "forward");
  EXPECT_EQ(PatternOf(f), "stumbles, then falls forward");
  // Falls to its own right (roll), turned 40 degrees to its left first: forward-right of where it
  // faced when pushed.
  const auto side = Made([](double t, Sample& s) {
    s.q = FromTilt({.roll_rad = std::min(t, 1.0) * 80 * kDeg, .yaw_rad = 40 * kDeg});
    s.posture = "settle";
  });
  f = Classify(Def(), side);
  EXPECT_EQ(f.outcome, "fell-side");
  EXPECT_EQ(PatternOf(f), "falls forward-right, turning left");  // its right, turned 40 deg left
  // Steps 5 cm back and to its left while balancing, stands again turned right.
  const auto stumble = Made([](double t, Sample& s) {
    const double k = std::min(t, 1.0);
    s.p_m = {0.035 * k, 0.0, -0.035 * k};
    s.q = FromTilt({.yaw_rad = -30 * kDeg * k});
    s.posture = t < 1.0 ? "balance" : "normal";
  });
  f = Classify(Def(), stumble);
  EXPECT_EQ(f.outcome, "stumbled");
  EXPECT_EQ(f.postures, "normal>balance>normal");
  EXPECT_EQ(PatternOf(f), "stumbles back-left, turning right");
  EXPECT_EQ(PatternOf(Classify(Def(), Made([](double, Sample&) {}))), "sways");
}

TEST(ForceExperiment, GridIsThePapersShape) {
  const auto singles = ExperimentGrid(Def(), false);
  EXPECT_EQ(singles.size(), 3u * 5u * 5u * 2u);  // 3 heights x 5 points x 5 directions x 2
  const auto all = ExperimentGrid(Def(), true);
  EXPECT_GT(all.size(), singles.size());
  std::set<std::string> ids;
  for (const Condition& c : all) ids.insert(c.id);
  EXPECT_EQ(ids.size(), all.size()) << "condition ids name files: they must be unique";
}

std::string Slurp(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The whole grid with double forces, as a user runs it: the paper's counts of distinct patterns
// are reached, every run has its state log, and the observer reports its accuracies.
TEST(ForceExperiment, ForcesFindThePapersPatternsAndTheObserverGuessesThem) {
  const auto dir = FreshDir("forces");
  auto r = RunKobito("experiment forces --double --no-sheets --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  const auto summary = nlohmann::json::parse(Slurp(dir / "summary.json"));
  EXPECT_GE(summary["single_patterns"].get<int>(), 17) << summary.dump(2);
  EXPECT_GE(summary["patterns"].get<int>(), 30) << summary.dump(2);
  EXPECT_EQ(summary["timeouts"].get<int>(), 0) << "every run came to rest";
  std::istringstream csv(Slurp(dir / "runs.csv"));
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    const std::string id = line.substr(0, line.find(','));
    EXPECT_TRUE(std::filesystem::exists(dir / "runs" / (id + ".jsonl"))) << id;
  }
  EXPECT_EQ(rows, summary["runs"].get<int>());
  r = RunKobito("experiment observe --runs " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  const auto seen = nlohmann::json::parse(Slurp(dir / "observe.json"));
  EXPECT_EQ(seen["trials"].get<int>(), 54);  // 3 x 3 points x 3 directions x 2 strengths
  for (const char* q : {"strength", "lateral_point", "height", "direction"})
    testing::Test::RecordProperty(std::string("observer_") + q,
                                  std::to_string(seen["accuracy"][q].get<double>()));
  EXPECT_GE(seen["accuracy"]["strength"].get<double>(), 0.5) << seen.dump(2);
  EXPECT_GE(seen["accuracy"]["direction"].get<double>(), 0.5) << seen.dump(2);
}

// The same seed gives the same bytes (a jittered seed here, so the jitter is deterministic too).
TEST(ForceExperiment, TwoRunsWriteByteIdenticalResults) {
  const auto data = test_support::SmallExperimentData();
  const auto a = FreshDir("a"), b = FreshDir("b");
  for (const auto& out : {a, b}) {
    auto r = RunKobito("experiment forces --double --no-sheets --seed 3 --data " + data.string() +
                       " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.text;
  }
  for (const char* file : {"runs.csv", "summary.json", "patterns.md"}) {
    EXPECT_FALSE(Slurp(a / file).empty()) << file;
    EXPECT_EQ(Slurp(a / file), Slurp(b / file)) << file;
  }
}

TEST(ForceExperiment, ObserveWithoutRunsSaysWhatToRunFirst) {
  const auto dir = FreshDir("empty");
  auto r = RunKobito("experiment observe --runs " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.text.find("run `kobito experiment forces --out"), std::string::npos) << r.text;
}

}  // namespace
}  // namespace kobito::runtime
