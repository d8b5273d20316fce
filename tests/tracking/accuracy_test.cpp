// Pose accuracy against the synthetic scene's ground truth at 1280x720, with noise, blur, lens
// distortion and lighting variation; the can moving 0.45-0.93 m from the camera, lifted and tilted.
#include <gtest/gtest.h>

#include <algorithm>

#include "fixture.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::tracking {
namespace {

struct Errors {
  std::vector<double> mm, deg;
  double Quantile(std::vector<double> v, double q) const {
    std::ranges::sort(v);
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
  }
};

TEST(Accuracy, CanInTableFrameWithinTheIssueBounds) {
  DefaultData d = LoadDefaultData();
  auto renderer = SceneRenderer::Create(d.tracking, d.scene.look, TableTop(d.world));
  ASSERT_TRUE(renderer);
  auto detector = TagDetector::Create(d.tracking.detector);
  ASSERT_TRUE(detector);
  Tracker tracker(d.tracking);
  Errors raw, filtered;
  int seen = 0;
  const int kFrames = 240;
  const int kStride = 3;  // every 3rd frame of the script: the whole path in a short test
  for (int i = 0; i < kFrames; ++i) {
    const std::int64_t index = std::int64_t(i) * kStride;
    SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_edge_m, index);
    GrayImage image = renderer->Render(truth, std::uint64_t(index));
    DetectionPlan plan = tracker.Plan();
    auto found =
        plan.full_frame ? detector->Detect(image) : detector->DetectInRegions(image, plan.regions);
    const TrackOutput& out =
        tracker.Update(StampNs(index) * 33'333'333, index, found, plan.full_frame);
    if (!out.T_table_can_measured) continue;
    ++seen;
    raw.mm.push_back(1000 * glm::length(out.T_table_can_measured->p - truth.T_table_can.p));
    raw.deg.push_back(glm::degrees(AngleBetween(out.T_table_can_measured->q, truth.T_table_can.q)));
  }
  EXPECT_GT(seen, kFrames * 95 / 100);
  const double med_mm = raw.Quantile(raw.mm, 0.5), p95_mm = raw.Quantile(raw.mm, 0.95);
  const double med_deg = raw.Quantile(raw.deg, 0.5), p95_deg = raw.Quantile(raw.deg, 0.95);
  RecordProperty("median_mm", std::to_string(med_mm));
  std::printf(
      "can in table frame over %d frames: position median %.3f mm, p95 %.3f mm, max %.3f mm; "
      "rotation median %.3f deg, p95 %.3f deg, max %.3f deg\n",
      seen, med_mm, p95_mm, raw.Quantile(raw.mm, 1.0), med_deg, p95_deg,
      raw.Quantile(raw.deg, 1.0));
  EXPECT_LT(med_mm, 1.0);
  EXPECT_LT(p95_mm, 3.0);
  EXPECT_LT(med_deg, 0.25);
  EXPECT_LT(p95_deg, 0.5);
}

}  // namespace
}  // namespace kobito::tracking

namespace kobito::tracking {
namespace {

// The near end of the range: a visitor holds the can 0.3 m in front of the camera, turning and
// tilting it (the scripted path keeps the can 0.45-0.93 m away).
TEST(Accuracy, CanHeldThirtyCentimetresFromTheCamera) {
  DefaultData d = LoadDefaultData();
  auto renderer = SceneRenderer::Create(d.tracking, d.scene.look, TableTop(d.world));
  auto detector = TagDetector::Create(d.tracking.detector);
  Tracker tracker(d.tracking);
  Errors err;
  SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_edge_m, 0);
  const glm::dvec3 forward = truth.T_table_camera.q * glm::dvec3(0, 0, 1);
  std::vector<TagDetection> found;
  for (int i = 0; i < 40; ++i) {
    const double a = i / 40.0;
    truth.T_table_can = {
        truth.T_table_camera.p + 0.3 * forward + glm::dvec3(0.03 * std::sin(6 * a), 0.02 * a, 0),
        glm::angleAxis(glm::radians(25.0 * std::sin(5 * a)), glm::dvec3(1, 0, 0)) *
            glm::angleAxis(glm::radians(40.0 + 30 * a), glm::dvec3(0, 1, 0))};
    Frame frame{renderer->Render(truth, std::uint64_t(i)), StampNs(i) * 33'333'333, i};
    const TrackOutput& out = TrackFrame(*detector, tracker, frame, found);
    if (!out.T_table_can_measured) continue;
    err.mm.push_back(1000 * glm::length(out.T_table_can_measured->p - truth.T_table_can.p));
    err.deg.push_back(glm::degrees(AngleBetween(out.T_table_can_measured->q, truth.T_table_can.q)));
  }
  ASSERT_GE(err.mm.size(), 38u);
  std::printf(
      "can at 0.3 m over %zu frames: position median %.3f mm, p95 %.3f mm; rotation median %.3f "
      "deg, "
      "p95 %.3f deg\n",
      err.mm.size(), err.Quantile(err.mm, 0.5), err.Quantile(err.mm, 0.95),
      err.Quantile(err.deg, 0.5), err.Quantile(err.deg, 0.95));
  EXPECT_LT(err.Quantile(err.mm, 0.5), 1.0);
  EXPECT_LT(err.Quantile(err.mm, 0.95), 3.0);
  EXPECT_LT(err.Quantile(err.deg, 0.5), 0.25);
  EXPECT_LT(err.Quantile(err.deg, 0.95), 0.5);
}

}  // namespace
}  // namespace kobito::tracking
