// Accuracy of what the simulation gets, the prop state's `can`, on every frame against the truth
// of that frame, on rendered 1280x720 frames with noise, blur, lens distortion and lighting
// variation: the scripted path (the can moving 0.45-0.93 m from the camera, lifted and tilted), a
// can held 0.3 m from the camera, a can pushed and stopped, a can at rest, and a fast can.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <numbers>

#include "fixture.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::tracking {
namespace {

constexpr StampNs kFrameNs = 33'333'333;

struct Errors {
  std::vector<double> mm, deg;
  void Add(const Pose& estimate, const Pose& truth) {
    mm.push_back(1000 * glm::length(estimate.p - truth.p));
    deg.push_back(glm::degrees(AngleBetween(estimate.q, truth.q)));
  }
  static double Quantile(std::vector<double> v, double q) {
    std::ranges::sort(v);
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
  }
  void Print(const char* what) const {
    std::printf(
        "%s over %zu frames: position median %.3f mm, p95 %.3f mm, max %.3f mm; rotation median "
        "%.3f deg, p95 %.3f deg, max %.3f deg\n",
        what, mm.size(), Quantile(mm, 0.5), Quantile(mm, 0.95), Quantile(mm, 1.0),
        Quantile(deg, 0.5), Quantile(deg, 0.95), Quantile(deg, 1.0));
  }
  // Issue 4's goal for the can in the table frame.
  void ExpectWithinTheIssueBounds() const {
    EXPECT_LT(Quantile(mm, 0.5), 1.0);
    EXPECT_LT(Quantile(mm, 0.95), 3.0);
    EXPECT_LT(Quantile(deg, 0.5), 0.25);
    EXPECT_LT(Quantile(deg, 0.95), 0.5);
  }
};

struct TrackedFrame {
  SceneTruth truth;
  TrackOutput out;
};

// Renders `frames` frames of `truth_at(i)` and tracks them live (ROI planning included).
std::vector<TrackedFrame> TrackRendered(const DefaultData& d,
                                        const std::function<SceneTruth(int)>& truth_at,
                                        int frames) {
  auto renderer = SceneRenderer::Create(d.tracking, d.scene.look, TableTop(d.world));
  auto detector = TagDetector::Create(d.tracking.detector);
  EXPECT_TRUE(renderer && detector);
  Tracker tracker(d.tracking);
  std::vector<TagDetection> found;
  std::vector<TrackedFrame> run;
  for (int i = 0; i < frames; ++i) {
    const SceneTruth truth = truth_at(i);
    const Frame frame{renderer->Render(truth, std::uint64_t(i)), StampNs(i) * kFrameNs, i};
    run.push_back({truth, TrackFrame(*detector, tracker, frame, found)});
  }
  return run;
}

// Every frame of the scripted path's first 12 s (a lift included).
TEST(Accuracy, TheCanTheSimulationGetsIsWithinTheIssueBoundsOnEveryFrameOfTheScriptedPath) {
  DefaultData d = LoadDefaultData();
  const auto run = TrackRendered(
      d, [&](int i) { return ScriptedTruth(d.scene.motion, d.tracking.can_size_m, i); }, 360);
  Errors state, raw;
  for (const TrackedFrame& f : run) {
    ASSERT_TRUE(f.out.prop.tracked) << "frame " << f.out.frame;
    state.Add(f.out.prop.T_table_can, f.truth.T_table_can);
    if (f.out.T_table_can_measured) raw.Add(*f.out.T_table_can_measured, f.truth.T_table_can);
  }
  state.Print("prop state, scripted path");
  raw.Print("raw measurement, scripted path");
  RecordProperty("state_median_um", int(1000 * Errors::Quantile(state.mm, 0.5)));
  RecordProperty("state_p95_um", int(1000 * Errors::Quantile(state.mm, 0.95)));
  EXPECT_GE(raw.mm.size(), run.size() * 98 / 100);
  state.ExpectWithinTheIssueBounds();
  raw.ExpectWithinTheIssueBounds();
}

// The near end of the range: a visitor holds the can 0.3 m in front of the camera, turning and
// tilting it (the scripted path keeps the can 0.45-0.93 m away).
TEST(Accuracy, CanHeldThirtyCentimetresFromTheCamera) {
  DefaultData d = LoadDefaultData();
  SceneTruth start = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  const glm::dvec3 forward = start.T_table_camera.q * glm::dvec3(0, 0, 1);
  const auto run = TrackRendered(
      d,
      [&](int i) {
        SceneTruth truth = start;
        const double a = i / 40.0;
        truth.T_table_can = {
            truth.T_table_camera.p + 0.3 * forward +
                glm::dvec3(0.03 * std::sin(6 * a), 0.02 * a, 0),
            glm::angleAxis(glm::radians(25.0 * std::sin(5 * a)), glm::dvec3(1, 0, 0)) *
                glm::angleAxis(glm::radians(40.0 + 30 * a), glm::dvec3(0, 1, 0))};
        return truth;
      },
      40);
  Errors state, raw;
  for (const TrackedFrame& f : run) {
    ASSERT_TRUE(f.out.prop.tracked) << "frame " << f.out.frame;
    EXPECT_TRUE(f.out.prop.held) << "frame " << f.out.frame;
    state.Add(f.out.prop.T_table_can, f.truth.T_table_can);
    if (f.out.T_table_can_measured) raw.Add(*f.out.T_table_can_measured, f.truth.T_table_can);
  }
  state.Print("prop state, held at 0.3 m");
  raw.Print("raw measurement, held at 0.3 m");
  ASSERT_GE(raw.mm.size(), run.size() - 1);
  state.ExpectWithinTheIssueBounds();
  raw.ExpectWithinTheIssueBounds();
}

// Pushed across the table at 0.2 m/s, stopped dead, then left alone for two seconds: the state
// does not run past the stop and does not jitter at rest.
TEST(Accuracy, APushedCanStopsWithoutOvershootAndRestsWithoutJitter) {
  DefaultData d = LoadDefaultData();
  const SceneTruth start = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  const glm::dvec3 dir(1, 0, 0);
  const glm::dvec3 from(-0.1, d.tracking.can_size_m / 2, 0.05);
  const int kMove = 30, kFrames = 100;  // 1 s at 0.2 m/s, then rest
  const glm::dvec3 stop = from + 0.2 * (kMove / 30.0) * dir;
  const glm::dquat q = glm::angleAxis(glm::radians(20.0), glm::dvec3(0, 1, 0));
  const auto run = TrackRendered(
      d,
      [&](int i) {
        SceneTruth truth = start;
        truth.T_table_can = {from + 0.2 * (std::min(i, kMove) / 30.0) * dir, q};
        return truth;
      },
      kFrames);
  double overshoot_m = 0;
  glm::dvec3 mean(0);
  const int kSettled = kMove + 10;
  for (int i = kMove; i < kFrames; ++i) {
    overshoot_m = std::max(overshoot_m, glm::dot(run[i].out.prop.T_table_can.p - stop, dir));
    if (i >= kSettled) mean += run[i].out.prop.T_table_can.p / double(kFrames - kSettled);
  }
  double jitter_m2 = 0;
  for (int i = kSettled; i < kFrames; ++i) {
    const glm::dvec3 e = run[i].out.prop.T_table_can.p - mean;
    jitter_m2 += glm::dot(e, e) / double(kFrames - kSettled);
  }
  Errors moving;
  for (int i = 5; i < kMove; ++i) moving.Add(run[i].out.prop.T_table_can, run[i].truth.T_table_can);
  moving.Print("prop state, pushed at 0.2 m/s");
  std::printf(
      "overshoot after the stop %.3f mm, jitter at rest %.4f mm RMS, speed at rest %.2f mm/s\n",
      1000 * overshoot_m, 1000 * std::sqrt(jitter_m2),
      1000 * glm::length(run.back().out.prop.v_m_s));
  EXPECT_LT(overshoot_m, 0.001);
  EXPECT_LT(std::sqrt(jitter_m2), 0.00005);
  EXPECT_LT(Errors::Quantile(moving.mm, 0.95), 3.0);
  EXPECT_LT(glm::length(run.back().out.prop.v_m_s), 0.002);
}

// Issue 13: at 0.5 m/s, 0.5 m from the camera (30 px a frame), the predicted regions keep the
// can: tracked on every frame, in ROI mode on at least 95 % of them (a full-frame pass every
// full_frame_interval frames included), measured on all but a rare rejected pose.
TEST(Accuracy, AFastCanStaysInRegionTrackingAndIsTrackedOnEveryFrame) {
  DefaultData d = LoadDefaultData();
  const SceneTruth start = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  const glm::dvec3 centre(0, d.tracking.can_size_m / 2, 0.21);  // 0.5 m from the camera
  const double amplitude_m = 0.2, period_s = 2 * std::numbers::pi * amplitude_m / 0.5;
  const int kFrames = 150;
  const auto run = TrackRendered(
      d,
      [&](int i) {
        SceneTruth truth = start;
        const double t = i / 30.0;
        truth.T_table_can = {
            centre + glm::dvec3(amplitude_m * std::sin(2 * std::numbers::pi * t / period_s), 0, 0),
            glm::angleAxis(glm::radians(30.0), glm::dvec3(0, 1, 0))};
        return truth;
      },
      kFrames);
  int roi = 0, measured = 0, tracked = 0;
  double distance_m = 0;
  Errors state;
  for (const TrackedFrame& f : run) {
    roi += f.out.full_frame ? 0 : 1;
    measured += f.out.T_table_can_measured ? 1 : 0;
    tracked += f.out.prop.tracked ? 1 : 0;
    distance_m =
        std::max(distance_m, glm::length(f.truth.T_table_can.p - f.truth.T_table_camera.p));
    state.Add(f.out.prop.T_table_can, f.truth.T_table_can);
  }
  state.Print("prop state, 0.5 m/s");
  std::printf("0.5 m/s: %d of %d frames in ROI mode, %d measured, distance up to %.2f m\n", roi,
              kFrames, measured, distance_m);
  EXPECT_EQ(tracked, kFrames);
  EXPECT_GE(measured, kFrames - 2);
  EXPECT_GE(roi, kFrames * 95 / 100);
  state.ExpectWithinTheIssueBounds();
}

}  // namespace
}  // namespace kobito::tracking
