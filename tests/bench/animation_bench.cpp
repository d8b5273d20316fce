// Posing 1000 Kobitos (15 joints) per frame: the nested keyframe-space evaluation (alone, and
// through the Animator with F and cross-fades) against freeform gradient-band interpolation, the
// scattered-point blend of engine blend spaces, over the same keyframes, in the same run.
// Prints the speed ratio at the end; the goal is under 1 ms per frame for 1000 characters.
//   build/release/tests/bench/animation_bench
#include <benchmark/benchmark.h>

#include <cstdio>
#include <limits>
#include <map>
#include <random>

#include "kobito/animation/animator.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito::animation {
namespace {

constexpr int kCharacters = 1000;
constexpr double kDt = 1.0 / 60.0;

const CharacterAnimation& Kobito() {
  static const CharacterAnimation a = [] {
    auto r = LoadCharacterAnimation(DefaultDataDir(), "kobito");
    if (!r) {
      std::fprintf(stderr, "%s\n", r.error().message().c_str());
      std::exit(1);
    }
    return std::move(*r);
  }();
  return a;
}

const KeyframeSet& Walk() { return Kobito().sets[Kobito().FindSet("walk")]; }

// Where the characters are in K, frame after frame: a random walk through the whole space.
struct Crowd {
  std::vector<KPoint> k;
  std::vector<Pose> poses;
  std::mt19937 rng{11};
  Crowd() : poses(kCharacters, RestPose(Kobito().model.skeleton)) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < kCharacters; ++i)
      k.push_back({u(rng), u(rng), (2 * u(rng) - 1) * 3.14159, (u(rng) - 0.5) * 3.14159});
  }
  void Advance() {
    for (KPoint& p : k) {
      p[kX] = std::fmod(p[kX] + 0.013, 1.0);
      p[kZ] = std::fmod(p[kZ] + 0.041, 1.0);
      p[kThetaX] = std::remainder(p[kThetaX] + 0.021, 2 * 3.14159265358979);
      p[kThetaZ] = 1.5 * std::sin(p[kThetaX]);
    }
  }
};

// Johansen's freeform gradient-band interpolation: the keyframes as scattered points of K (a
// coordinate a keyframe holds along is taken as 0, as Table 1 writes it); the weight of point i
// is the smallest, over the other points j, of 1 - (p - pi).(pj - pi) / |pj - pi|^2, clamped at 0,
// then normalised. O(n^2) per evaluation, with 1 / |pj - pi|^2 precomputed.
class GradientBand {
 public:
  explicit GradientBand(const KeyframeSet& set) {
    for (size_t i = 0; i < set.keyframe_count(); ++i) {
      KPoint p{};
      for (int a = 0; a < kAxisCount; ++a) p[a] = set.keyframe_at(i)[a].value_or(0.0);
      points_.push_back(p);
      poses_.push_back(set.keyframe_pose(i));
    }
    const size_t n = points_.size();
    inv_len2_.resize(n * n);
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < n; ++j) {
        double l2 = 0.0;
        for (int a = 0; a < kAxisCount; ++a)
          l2 += (points_[j][a] - points_[i][a]) * (points_[j][a] - points_[i][a]);
        inv_len2_[i * n + j] = i == j ? 0.0 : 1.0 / l2;
      }
    weights_.resize(n);
  }

  void Evaluate(const KPoint& p, Pose& out) {
    const size_t n = points_.size();
    double total = 0.0;
    for (size_t i = 0; i < n; ++i) {
      double h = std::numeric_limits<double>::infinity();
      KPoint pi{};
      for (int a = 0; a < kAxisCount; ++a) pi[a] = p[a] - points_[i][a];
      for (size_t j = 0; j < n && h > 0.0; ++j) {
        if (j == i) continue;
        double dot = 0.0;
        for (int a = 0; a < kAxisCount; ++a) dot += pi[a] * (points_[j][a] - points_[i][a]);
        h = std::min(h, 1.0 - dot * inv_len2_[i * n + j]);
      }
      weights_[i] = std::max(h, 0.0);
      total += weights_[i];
    }
    out.root_m = glm::dvec3(0.0);
    for (glm::dquat& q : out.local_rotations) q = glm::dquat(0, 0, 0, 0);
    for (size_t i = 0; i < n; ++i) {
      if (weights_[i] == 0.0) continue;
      const double w = weights_[i] / total;
      out.root_m += w * poses_[i].root_m;
      for (size_t j = 0; j < out.local_rotations.size(); ++j) {
        const glm::dquat& q = poses_[i].local_rotations[j];
        out.local_rotations[j] += (glm::dot(q, out.local_rotations[j]) < 0.0 ? -w : w) * q;
      }
    }
    for (glm::dquat& q : out.local_rotations) q = glm::normalize(q);
  }

 private:
  std::vector<KPoint> points_;
  std::vector<Pose> poses_;
  std::vector<double> inv_len2_;
  std::vector<double> weights_;
};

void BM_GradientBand(benchmark::State& state) {
  Crowd crowd;
  GradientBand band(Walk());
  for (auto _ : state) {
    for (int c = 0; c < kCharacters; ++c) band.Evaluate(crowd.k[c], crowd.poses[c]);
    benchmark::DoNotOptimize(crowd.poses.data());
    crowd.Advance();
  }
  state.SetItemsProcessed(state.iterations() * kCharacters);
}
BENCHMARK(BM_GradientBand)->Unit(benchmark::kMillisecond);

void BM_Nested(benchmark::State& state) {
  Crowd crowd;
  const KeyframeSet& walk = Walk();
  for (auto _ : state) {
    for (int c = 0; c < kCharacters; ++c)
      EvaluateJob{.set = &walk, .at = crowd.k[c], .out = &crowd.poses[c]}.Run();
    benchmark::DoNotOptimize(crowd.poses.data());
    crowd.Advance();
  }
  state.SetItemsProcessed(state.iterations() * kCharacters);
}
BENCHMARK(BM_Nested)->Unit(benchmark::kMillisecond);

// The whole per-tick job: F from a body state, set choice, and a cross-fade under way for the
// characters whose action changed (every character changes action every 30 ticks, staggered).
void BM_AnimatorWithCrossFade(benchmark::State& state) {
  Crowd crowd;
  std::vector<Animator> animators(kCharacters, Animator(Kobito()));
  const Action actions[] = {Action::kWalk, Action::kRun, Action::kPush, Action::kWalk,
                            Action::kTurnLeft};
  long tick = 0;
  for (auto _ : state) {
    for (int c = 0; c < kCharacters; ++c) {
      const glm::dquat q = glm::angleAxis(crowd.k[c][kThetaX], glm::dvec3(1, 0, 0));
      const glm::dvec3 v = q * glm::dvec3(0.0, 0.0, 0.06);
      animators[c].Update(q, v, {}, kDt, actions[((tick + c) / 30) % 5], crowd.poses[c]);
    }
    benchmark::DoNotOptimize(crowd.poses.data());
    crowd.Advance();
    ++tick;
  }
  state.SetItemsProcessed(state.iterations() * kCharacters);
}
BENCHMARK(BM_AnimatorWithCrossFade)->Unit(benchmark::kMillisecond);

// Console output plus the ratios against the baseline at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      // With --benchmark_repetitions the median stands for the benchmark.
      if (r.run_type == Run::RT_Aggregate ? r.aggregate_name != "median" : r.repetitions > 1)
        continue;
      ms_per_frame_[r.run_name.function_name] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const double base = ms_per_frame_["BM_GradientBand"];
    for (const auto& [name, ms] : ms_per_frame_)
      std::printf("%-26s %8.3f ms per frame of %d characters, %.1fx the gradient band's speed\n",
                  name.c_str(), ms, kCharacters, base / ms);
  }

 private:
  std::map<std::string, double> ms_per_frame_;
};

}  // namespace
}  // namespace kobito::animation

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  kobito::animation::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
