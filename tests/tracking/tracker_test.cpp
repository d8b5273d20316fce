// The tracker on detections generated from ground truth (no rendering): flips, occlusion, loss.
#include "kobito/tracking/tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "fixture.hpp"

namespace kobito::tracking {
namespace {

constexpr StampNs kFrameNs = 33'333'333;

std::vector<TagDetection> Detections(const DefaultData& d, const SceneTruth& truth,
                                     std::mt19937& rng, double noise_px) {
  std::vector<TagDetection> out;
  const Pose T_camera_table = Inverse(truth.T_table_camera);
  AppendSyntheticDetections(d.tracking.camera, d.tracking.table, T_camera_table, noise_px, rng,
                            out);
  AppendSyntheticDetections(d.tracking.camera, d.tracking.can, T_camera_table * truth.T_table_can,
                            noise_px, rng, out);
  return out;
}

TEST(Tracker, NoFlipsInTenThousandFramesOfNearlyFrontoParallelFaces) {
  DefaultData d = LoadDefaultData();
  Tracker tracker(d.tracking);
  std::mt19937 rng(7);
  SceneTruth truth;
  // The camera level with the can, 0.45-0.75 m away, so a single face is seen nearly head-on,
  // where a planar tag's two pose solutions are closest. Corner noise 0.15 px per axis: what the
  // detector reaches on rendered frames (detector_test). Beyond ~0.8 m a single 6 cm tag seen
  // head-on has a rotation noise near 10 deg at that corner noise, flip or not.
  truth.T_table_camera = LookAt({0.0, 0.12, 0.7}, {0.0, 0.04, 0.0});
  int flips = 0, measured = 0;
  double worst_deg = 0;
  for (int i = 0; i < 10000; ++i) {
    const double t = i / 30.0;
    const double yaw = glm::radians(12.0) * std::sin(t / 3.0);
    const double lift = std::max(0.0, std::sin(t / 9.0)) * 0.1;  // lifted half of the time
    const double tilt = glm::radians(8.0) * std::sin(t / 4.0) * (lift > 0 ? 1.0 : 0.0);
    truth.T_table_can = {
        {0.05 * std::sin(t / 5.0), d.tracking.can_size_m / 2 + lift,
         0.1 - 0.15 * std::sin(t / 7.0)},
        glm::angleAxis(tilt, glm::dvec3(1, 0, 0)) * glm::angleAxis(yaw, glm::dvec3(0, 1, 0))};
    const auto found = Detections(d, truth, rng, 0.15);
    const TrackOutput& out = tracker.Update(StampNs(i) * kFrameNs, i, found, true);
    if (!out.T_table_can_measured) continue;
    ++measured;
    const double deg = glm::degrees(AngleBetween(out.T_table_can_measured->q, truth.T_table_can.q));
    worst_deg = std::max(worst_deg, deg);
    flips += deg > 10.0 ? 1 : 0;
  }
  std::printf("10000 frames: %d measured, worst rotation error %.2f deg\n", measured, worst_deg);
  EXPECT_EQ(measured, 10000);
  EXPECT_EQ(flips, 0);
}

TEST(Tracker, OneFaceOrPartOfItKeepsTheCanTracked) {
  DefaultData d = LoadDefaultData();
  Tracker tracker(d.tracking);
  std::mt19937 rng(3);
  SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  for (int i = 0; i < 10; ++i)
    tracker.Update(StampNs(i) * kFrameNs, i, Detections(d, truth, rng, 0.2), true);
  // Only the front tag (id 1) visible, then only three of its corners' worth: one tag is all
  // there is per face here, so "part of a face" is the one tag on it.
  for (int i = 10; i < 20; ++i) {
    auto found = Detections(d, truth, rng, 0.2);
    std::erase_if(found, [](const TagDetection& t) { return t.id < 10 && t.id != 1; });
    const TrackOutput& out = tracker.Update(StampNs(i) * kFrameNs, i, found, true);
    ASSERT_TRUE(out.T_table_can_measured) << "frame " << i;
    EXPECT_LT(1000 * glm::length(out.T_table_can_measured->p - truth.T_table_can.p), 5.0);
    EXPECT_TRUE(out.prop.tracked);
  }
}

TEST(Tracker, ThousandsOfDuplicateDetectionsCountAsTheTagOnce) {
  DefaultData d = LoadDefaultData();
  Tracker once(d.tracking), duplicated(d.tracking);
  std::mt19937 rng(5);
  const SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  for (int i = 0; i < 3; ++i) {
    const auto found = Detections(d, truth, rng, 0.2);
    auto copies = found;
    const auto can_tag =
        std::ranges::find_if(found, [](const TagDetection& t) { return t.id < 10; });
    ASSERT_NE(can_tag, found.end());
    copies.insert(copies.end(), 4095, *can_tag);  // a broken detector or a crafted track
    const TrackOutput& a = once.Update(StampNs(i) * kFrameNs, i, found, true);
    const TrackOutput& b = duplicated.Update(StampNs(i) * kFrameNs, i, copies, true);
    ASSERT_TRUE(a.can && b.can && a.T_table_can_measured && b.T_table_can_measured)
        << "frame " << i;
    EXPECT_EQ(b.can->tags, a.can->tags) << "frame " << i;  // the pose log's "tags"
    EXPECT_EQ(b.T_table_can_measured->p, a.T_table_can_measured->p) << "frame " << i;
    EXPECT_EQ(b.T_table_can_measured->q, a.T_table_can_measured->q) << "frame " << i;
  }
}

TEST(Tracker, AllTagsHiddenLosesTheCanAfterTheTimeoutAndReacquires) {
  DefaultData d = LoadDefaultData();
  Tracker tracker(d.tracking);
  std::mt19937 rng(5);
  SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  int i = 0;
  for (; i < 10; ++i)
    tracker.Update(StampNs(i) * kFrameNs, i, Detections(d, truth, rng, 0.2), true);
  const Pose before = tracker.output().prop.T_table_can;
  const int hold_frames = int(d.tracking.prop.hold_s * 30);
  for (int k = 0; k < hold_frames + 3; ++k, ++i) {
    auto found = Detections(d, truth, rng, 0.2);
    std::erase_if(found, [](const TagDetection& t) { return t.id < 10; });
    const TrackOutput& out = tracker.Update(StampNs(i) * kFrameNs, i, found, true);
    EXPECT_EQ(out.prop.tracked, k < hold_frames) << "frame " << k << " after hiding";
    EXPECT_EQ(out.prop.T_table_can.p, before.p);  // held where it was last seen
  }
  const TrackOutput& out =
      tracker.Update(StampNs(i) * kFrameNs, i, Detections(d, truth, rng, 0.2), true);
  EXPECT_TRUE(out.prop.tracked);
  EXPECT_LT(1000 * glm::length(out.prop.T_table_can.p - truth.T_table_can.p), 2.0);
}

}  // namespace
}  // namespace kobito::tracking

namespace kobito::tracking {
namespace {

TEST(Tracker, MovingWindowFollowsTheCameraEveryFrame) {
  DefaultData d = LoadDefaultData();
  d.tracking.pose.camera_mode = CameraMode::kMoving;
  d.scene.motion.sway_m = 0.08;
  Tracker tracker(d.tracking);
  std::mt19937 rng(9);
  double worst_mm = 0, worst_can_mm = 0;
  for (int i = 0; i < 150; ++i) {
    const SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, i);
    const TrackOutput& out =
        tracker.Update(StampNs(i) * kFrameNs, i, Detections(d, truth, rng, 0.15), true);
    ASSERT_TRUE(out.camera_known && out.T_table_can_measured) << "frame " << i;
    worst_mm =
        std::max(worst_mm, 1000 * glm::length(out.T_table_camera.p - truth.T_table_camera.p));
    worst_can_mm = std::max(worst_can_mm,
                            1000 * glm::length(out.T_table_can_measured->p - truth.T_table_can.p));
  }
  EXPECT_LT(worst_mm, 5.0);
  EXPECT_LT(worst_can_mm, 3.0);
}

}  // namespace
}  // namespace kobito::tracking

namespace kobito::tracking {
namespace {

TEST(Tracker, StaticWindowHoldsItsPoseAndNoticesWhenMoved) {
  DefaultData d = LoadDefaultData();
  Tracker tracker(d.tracking);
  std::mt19937 rng(4);
  SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  int i = 0;
  auto step = [&] {
    const DetectionPlan plan = tracker.Plan();
    auto found = Detections(d, truth, rng, 0.15);
    if (!plan.full_frame) std::erase_if(found, [](const TagDetection& t) { return t.id >= 10; });
    tracker.Update(StampNs(i) * kFrameNs, i, found, plan.full_frame);
    ++i;
  };
  for (int k = 0; k < 90; ++k) step();
  const Pose held = tracker.output().T_table_camera;
  EXPECT_LT(1000 * glm::length(held.p - truth.T_table_camera.p), 1.0);
  // Someone moves the window 4 cm: the next full-frame pass notices, the pose is measured again.
  truth.T_table_camera =
      LookAt(d.scene.motion.eye_m + glm::dvec3(0.04, 0, 0), d.scene.motion.target_m);
  for (int k = 0; k < d.tracking.roi.full_frame_interval + d.tracking.pose.static_refine_frames;
       ++k)
    step();
  EXPECT_LT(1000 * glm::length(tracker.output().T_table_camera.p - truth.T_table_camera.p), 1.0);
}

}  // namespace
}  // namespace kobito::tracking
