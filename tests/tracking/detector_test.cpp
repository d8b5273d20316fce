// Detection on rendered frames: every visible tag found, corners where the camera model puts them.
#include "kobito/tracking/detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "fixture.hpp"
#include "kobito/tracking/projection.hpp"

namespace kobito::tracking {
namespace {

TEST(Detector, FindsTagCornersWithoutBiasAndMedianErrorUnderAThirdOfAPixel) {
  DefaultData d = LoadDefaultData();
  d.scene.look.noise_sigma = 0;
  d.scene.look.blur_sigma_px = {0.6, 0.6};
  auto renderer = SceneRenderer::Create(d.tracking, d.scene.look, TableTop(d.world));
  ASSERT_TRUE(renderer) << renderer.error().message();
  auto detector = TagDetector::Create(d.tracking.detector);
  ASSERT_TRUE(detector);
  SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0);
  GrayImage image = renderer->Render(truth, 1);
  const Pose T_camera_table = Inverse(truth.T_table_camera);
  std::vector<TagDetection> found = detector->Detect(image);
  EXPECT_GE(found.size(), 9u);
  glm::dvec2 mean_offset(0);
  std::vector<double> errors;
  int n = 0;
  for (const TagDetection& det : found) {
    const TagPlacement* tag = d.tracking.table.Find(det.id);
    Pose T_camera_tag;
    if (tag) {
      T_camera_tag = T_camera_table * tag->T_object_tag;
    } else {
      tag = d.tracking.can.Find(det.id);
      ASSERT_NE(tag, nullptr) << "unknown id " << det.id;
      T_camera_tag = T_camera_table * truth.T_table_can * tag->T_object_tag;
    }
    auto corners = TagCornersInTag(tag->size_m);
    for (int k = 0; k < 4; ++k) {
      glm::dvec2 truth_px = Project(d.tracking.camera, T_camera_tag * corners[k]);
      glm::dvec2 e = det.corners_px[k] - truth_px;
      mean_offset += e;
      errors.push_back(glm::length(e));
      ++n;
    }
  }
  mean_offset /= double(n);
  EXPECT_LT(glm::length(mean_offset), 0.1) << mean_offset.x << ", " << mean_offset.y;
  // Pixel conventions: a half-pixel slip between apriltag and OpenCV would show as a mean offset.
  std::ranges::sort(errors);
  EXPECT_LT(errors[errors.size() / 2], 0.3);
  EXPECT_LT(errors.back(), 1.0);
}

}  // namespace
}  // namespace kobito::tracking

namespace kobito::tracking {
namespace {

TEST(Detector, RejectsByDecisionMarginAndFindsTheSameInRegions) {
  DefaultData d = LoadDefaultData();
  auto renderer = SceneRenderer::Create(d.tracking, d.scene.look, TableTop(d.world));
  ASSERT_TRUE(renderer);
  GrayImage image = renderer->Render(ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 0), 1);
  DetectorSettings strict = d.tracking.detector;
  strict.min_decision_margin = 1000;  // above any real margin
  EXPECT_TRUE(TagDetector::Create(strict)->Detect(image).empty());
  auto detector = TagDetector::Create(d.tracking.detector);
  const auto all = detector->Detect(image);
  ASSERT_FALSE(all.empty());
  // A region around the first tag finds it again, in full-frame pixel coordinates.
  const TagDetection& first = all.front();
  const PixelRect box{int(first.corners_px[3].x) - 30, int(first.corners_px[3].y) - 30, 120, 120};
  std::vector<PixelRect> regions{box, box};  // overlapping regions report a tag once
  const auto again = detector->DetectInRegions(image, regions);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].id, first.id);
  for (int k = 0; k < 4; ++k)
    EXPECT_LT(glm::length(again[0].corners_px[k] - first.corners_px[k]), 0.5);
  auto unknown = TagDetector::Create({.family = "tag99h1"});
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().message(), "detector.family: unknown tag family 'tag99h1'");
}

}  // namespace
}  // namespace kobito::tracking
