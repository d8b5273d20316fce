// Tag-layout calibration on captures projected through the camera model with corner noise (fast):
// the can's and the table's true layouts recovered rather than the nominal ones, a cube calibrated
// through a chain of faces, outliers, and the captures that cannot determine a layout.
#include "kobito/calibration/layout_calibration.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <glm/gtx/quaternion.hpp>

#include "kobito/calibration/synthetic_capture.hpp"
#include "layout_fixture.hpp"

namespace kobito::calibration {
namespace {

using tracking::DefaultData;

// The detections of `layout` seen at each T_camera_object, corners with Gaussian noise.
std::vector<CaptureFrame> Project(const CameraModel& camera, const TagLayout& layout,
                                  const std::vector<Pose>& T_camera_object, double noise_px,
                                  unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::vector<CaptureFrame> frames;
  for (size_t k = 0; k < T_camera_object.size(); ++k) {
    CaptureFrame f{std::int64_t(k), {}};
    tracking::AppendSyntheticDetections(camera, layout, T_camera_object[k], noise_px, rng,
                                        f.detections);
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<Pose> CameraObjectPoses(CaptureObject object, const DefaultData& d, int views) {
  SyntheticCaptureDef def = DefaultLayoutDef().synthetic;
  def.frames = views;
  std::vector<Pose> poses;
  for (const tracking::SceneTruth& v : CaptureMotion(object, def, tracking::TableTop(d.world)))
    poses.push_back(tracking::Inverse(v.T_table_camera) *
                    (object == CaptureObject::kCan ? v.T_table_can : Pose{}));
  return poses;
}

TEST(LayoutCalibration, CanRecoversThePerturbedTruthNotTheNominal) {
  const DefaultData d = tracking::LoadDefaultData();
  const TagLayout truth = Perturbed(d.tracking.can, 0);
  const Worst off = Compare(truth, d.tracking.can);
  ASSERT_GT(off.mm, 2.0);  // the nominal layout would fail the bounds below
  ASSERT_GT(off.deg, 1.5);
  const auto capture =
      Project(d.tracking.camera, truth, CameraObjectPoses(CaptureObject::kCan, d, 24), 0.2);
  auto r = CalibrateLayout(
      {d.tracking.camera, d.tracking.can, 0, ObjectFrame::kReferenceTag, d.tracking.pose}, capture,
      Settings());
  ASSERT_TRUE(r) << r.error().message();
  const Worst w = Compare(r->layout, truth);
  std::printf(
      "can, 24 views, 0.2 px noise: worst tag %.3f mm, %.3f deg from the truth (nominal: "
      "%.2f mm, %.2f deg); RMS %.3f px\n",
      w.mm, w.deg, off.mm, off.deg, r->rms_px);
  EXPECT_LT(w.mm, 1.0);
  EXPECT_LT(w.deg, 0.5);
  EXPECT_NEAR(r->rms_px, 0.2, 0.05);  // the residuals are the noise
  for (const TagReport& t : r->tags) {
    EXPECT_GE(t.views, 3) << t.id;
    EXPECT_FALSE(t.suspect) << t.id;
    EXPECT_NEAR(t.moved_mm,
                1000 * glm::length(truth.Find(t.id)->T_object_tag.p -
                                   d.tracking.can.Find(t.id)->T_object_tag.p),
                1.0)
        << t.id;
  }
}

TEST(LayoutCalibration, NoiseFreeCaptureIsRecoveredExactly) {
  // Also shows the solver's projection is the tracker's: any difference would remain as residual.
  const DefaultData d = tracking::LoadDefaultData();
  const TagLayout truth = Perturbed(d.tracking.can, 1);
  const auto capture =
      Project(d.tracking.camera, truth, CameraObjectPoses(CaptureObject::kCan, d, 12), 0.0);
  auto r = CalibrateLayout(
      {d.tracking.camera, d.tracking.can, 1, ObjectFrame::kReferenceTag, d.tracking.pose}, capture,
      Settings());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_LT(r->rms_px, 1e-6);
  const Worst w = Compare(r->layout, truth);
  EXPECT_LT(w.mm, 1e-5);
  EXPECT_LT(w.deg, 1e-5);
}

// A cube with a tag on each of its six faces, seen only two adjacent faces at a time along the
// chain top - front - right - back - left - bottom: opposite faces are never seen together, and
// the bottom is five faces from the reference on top.
TEST(LayoutCalibration, CubeCalibratesThroughTheFacesBetweenOppositeOnes) {
  const DefaultData d = tracking::LoadDefaultData();
  TagLayout nominal = d.tracking.can;
  nominal.tags.push_back({5, 0.06, {{0, -0.04, 0}, glm::normalize(glm::dquat(1, -1, 0, 0))}});
  const TagLayout truth = Perturbed(nominal, 0);
  const std::vector<glm::dvec3> normal = {{0, 1, 0}, {0, 0, 1},  {0, 0, -1},
                                          {1, 0, 0}, {-1, 0, 0}, {0, -1, 0}};  // by tag id
  const std::vector<std::pair<int, int>> chain = {{0, 1}, {1, 3}, {3, 2}, {2, 4}, {4, 5}};
  std::vector<Pose> poses;
  std::vector<std::pair<int, int>> shown;
  for (const auto& [a, b] : chain) {
    for (int k = 0; k < 8; ++k) {
      // From between the two faces, swung towards one or the other and rolled.
      const double swing = glm::radians(-20.0 + 40.0 * k / 7);
      const glm::dvec3 mid = glm::normalize(normal[a] + normal[b]);
      const glm::dvec3 to_camera = glm::angleAxis(swing, glm::cross(normal[a], normal[b])) * mid;
      const glm::dquat q = glm::angleAxis(glm::radians(30.0 * std::sin(k)), glm::dvec3(0, 0, -1)) *
                           glm::rotation(to_camera, glm::dvec3(0, 0, -1));
      poses.push_back({{0.01 * std::sin(k), 0.01 * std::cos(k), 0.35}, glm::normalize(q)});
      shown.push_back({a, b});
    }
  }
  auto capture = Project(d.tracking.camera, truth, poses, 0.2);
  for (size_t k = 0; k < capture.size(); ++k)
    std::erase_if(capture[k].detections, [&](const tracking::TagDetection& det) {
      return det.id != shown[k].first && det.id != shown[k].second;
    });
  for (size_t k = 0; k < capture.size(); ++k) ASSERT_EQ(capture[k].detections.size(), 2u) << k;
  auto r =
      CalibrateLayout({d.tracking.camera, nominal, 0, ObjectFrame::kReferenceTag, d.tracking.pose},
                      capture, Settings());
  ASSERT_TRUE(r) << r.error().message();
  const Worst w = Compare(r->layout, truth);
  std::printf(
      "cube by a chain of 5 face pairs, 8 views each, 0.2 px: worst tag %.3f mm, %.3f deg\n", w.mm,
      w.deg);
  EXPECT_LT(w.mm, 2.0);
}

TEST(LayoutCalibration, TableFrameIsTheTagsFittedPlaneAndTheirFitOntoTheNominalLayout) {
  const DefaultData d = tracking::LoadDefaultData();
  // The true tags lie flat on the table (y = 0), each slid by up to 4 mm and turned by up to
  // 2.5 deg in the plane; the slides neither move nor turn the layout as a whole, so the nominal
  // layout's table frame is the truth's.
  TagLayout truth = d.tracking.table;
  const size_t n = truth.tags.size();
  std::vector<glm::dvec3> slide(n), arm(n);
  glm::dvec3 mean_slide(0), centre(0);
  for (size_t i = 0; i < n; ++i) {
    slide[i] = {4e-3 * std::sin(2.1 * double(i)), 0, 4e-3 * std::cos(1.3 * double(i))};
    mean_slide += slide[i] / double(n);
    centre += truth.tags[i].T_object_tag.p / double(n);
  }
  double turn = 0, arm_sq = 0;
  for (size_t i = 0; i < n; ++i) {
    arm[i] = truth.tags[i].T_object_tag.p - centre;
    slide[i] -= mean_slide;
    turn += arm[i].x * slide[i].z - arm[i].z * slide[i].x;
    arm_sq += glm::dot(arm[i], arm[i]);
  }
  for (size_t i = 0; i < n; ++i) {
    TagPlacement& t = truth.tags[i];
    t.T_object_tag.p += slide[i] - turn / arm_sq * glm::dvec3(-arm[i].z, 0, arm[i].x);
    t.T_object_tag.q =
        glm::angleAxis(glm::radians(2.5 * std::sin(double(i))), glm::dvec3(0, 1, 0)) *
        t.T_object_tag.q;
  }
  const Worst off = Compare(truth, d.tracking.table);
  ASSERT_GT(off.mm, 3.0);
  const auto capture =
      Project(d.tracking.camera, truth, CameraObjectPoses(CaptureObject::kTable, d, 24), 0.2);
  auto r = CalibrateLayout(
      {d.tracking.camera, d.tracking.table, 10, ObjectFrame::kTablePlane, d.tracking.pose}, capture,
      Settings());
  ASSERT_TRUE(r) << r.error().message();
  const Worst w = Compare(r->layout, truth);
  std::printf(
      "table, 24 views, 0.2 px: worst tag %.3f mm, %.3f deg from the truth (nominal: %.2f "
      "mm, %.2f deg)\n",
      w.mm, w.deg, off.mm, off.deg);
  EXPECT_LT(w.mm, 1.0);
  EXPECT_LT(w.deg, 0.5);
  glm::dvec3 measured_centre(0);
  for (const TagPlacement& t : r->layout.tags) measured_centre += t.T_object_tag.p / double(n);
  EXPECT_LT(glm::length(measured_centre - centre),
            1e-9);  // on the table top, where the nominal's is
  for (const TagReport& t : r->tags) EXPECT_LT(t.off_plane_mm, 0.5) << t.id;
}

TEST(LayoutCalibration, MisdetectedCornersAreLeftOut) {
  const DefaultData d = tracking::LoadDefaultData();
  const TagLayout truth = Perturbed(d.tracking.can, 0);
  auto capture =
      Project(d.tracking.camera, truth, CameraObjectPoses(CaptureObject::kCan, d, 24), 0.2);
  for (size_t k = 0; k < capture.size(); k += 4)  // every 4th frame: one tag's corner 15 px off
    capture[k].detections.back().corners_px[2] += glm::dvec2(15, -9);
  auto r = CalibrateLayout(
      {d.tracking.camera, d.tracking.can, 0, ObjectFrame::kReferenceTag, d.tracking.pose}, capture,
      Settings());
  ASSERT_TRUE(r) << r.error().message();
  const Worst w = Compare(r->layout, truth);
  EXPECT_LT(w.mm, 1.0);
  EXPECT_LT(w.deg, 0.5);
}

TEST(LayoutCalibration, TagNeverSeenWithTheOthersIsNamedWithWhatToCapture) {
  const DefaultData d = tracking::LoadDefaultData();
  auto capture = Project(d.tracking.camera, d.tracking.can,
                         CameraObjectPoses(CaptureObject::kCan, d, 24), 0.2);
  // Tag 3 only ever alone: whenever it is in view, the others are not.
  int alone = 0;
  for (CaptureFrame& f : capture) {
    if (std::ranges::count(f.detections, 3, &tracking::TagDetection::id) == 0) continue;
    std::erase_if(f.detections, [](const tracking::TagDetection& det) { return det.id != 3; });
    ++alone;
  }
  auto r = CalibrateLayout(
      {d.tracking.camera, d.tracking.can, 0, ObjectFrame::kReferenceTag, d.tracking.pose}, capture,
      Settings());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            "can layout: tag 3 was seen in " + std::to_string(alone) +
                " frames but never together with another of the can's tags: capture frames that "
                "show tag 3 together with at least one of tags 0, 1, 2, 4");

  // The front (1) and the right (3) only ever with each other.
  auto pair = Project(d.tracking.camera, d.tracking.can,
                      CameraObjectPoses(CaptureObject::kCan, d, 24), 0.2);
  for (CaptureFrame& f : pair) {
    auto is_pair = [](const tracking::TagDetection& det) { return det.id == 1 || det.id == 3; };
    if (std::ranges::any_of(f.detections, is_pair))
      std::erase_if(f.detections, [&](const auto& det) { return !is_pair(det); });
  }
  r = CalibrateLayout(
      {d.tracking.camera, d.tracking.can, 0, ObjectFrame::kReferenceTag, d.tracking.pose}, pair,
      Settings());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            "can layout: tag 1 is never seen together with tags 0, 2, 4 (only with tags 3); tag 3 "
            "is never seen together with tags 0, 2, 4 (only with tags 1): capture frames that "
            "show each of tags 1, 3 together with at least one of tags 0, 2, 4");
}

TEST(LayoutCalibration, TooFewFramesAndNeverSeenTagsAreBadInput) {
  const DefaultData d = tracking::LoadDefaultData();
  const auto all = Project(d.tracking.camera, d.tracking.can,
                           CameraObjectPoses(CaptureObject::kCan, d, 24), 0.2);
  const LayoutProblem problem{d.tracking.camera, d.tracking.can, 0, ObjectFrame::kReferenceTag,
                              d.tracking.pose};
  const auto few = std::span(all).first(4);
  const auto shown =
      std::ranges::count_if(few, [](const CaptureFrame& f) { return f.detections.size() >= 2; });
  ASSERT_LT(shown, 5);
  auto r = CalibrateLayout(problem, few, Settings());
  ASSERT_FALSE(r);
  EXPECT_EQ(
      r.error().message(),
      "can layout: only " + std::to_string(shown) +
          " frames show two or more of its tags (at least 5 are needed): "
          "capture more frames in which two or more of the can's tags are in view at once, from "
          "different angles");

  TagLayout more = d.tracking.can;
  more.tags.push_back({9, 0.06, {{0, -0.04, 0}, glm::normalize(glm::dquat(1, -1, 0, 0))}});
  r = CalibrateLayout({d.tracking.camera, more, 0, ObjectFrame::kReferenceTag, d.tracking.pose},
                      all, Settings());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            "can layout: tag 9 was never seen: capture frames that show tag 9 together with at "
            "least one of tags 0, 1, 2, 3, 4");

  r = CalibrateLayout(
      {d.tracking.camera, d.tracking.can, 7, ObjectFrame::kReferenceTag, d.tracking.pose}, all,
      Settings());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(), "can layout: the reference tag 7 is not in the layout");
}

TEST(LayoutCalibration, RigidFitRecoversAKnownTransform) {
  // The default can's tag corners, moved by a known transform: the fit undoes it exactly, in 3D
  // and (a turn about y only, as the table's in-plane fit) about an axis.
  const DefaultData d = tracking::LoadDefaultData();
  std::vector<glm::dvec3> to;
  for (const TagPlacement& t : d.tracking.can.tags)
    for (const glm::dvec3& c : tracking::TagCornersInTag(t.size_m))
      to.push_back(t.T_object_tag * c);
  for (const Pose& T :
       {Pose{{0.01, -0.02, 0.3}, glm::angleAxis(2.0, glm::normalize(glm::dvec3(1, -2, 0.5)))},
        Pose{{-0.2, 0.0, 0.1}, glm::angleAxis(-0.7, glm::dvec3(0, 1, 0))}}) {
    std::vector<glm::dvec3> from;
    for (const glm::dvec3& p : to) from.push_back(tracking::Inverse(T) * p);
    const bool about_y = T.q.x == 0 && T.q.z == 0;
    const Pose fit = about_y ? FitRigid(from, to, glm::dvec3(0, 2, 0)) : FitRigid(from, to);
    EXPECT_LT(glm::length(fit.p - T.p), 1e-12);
    EXPECT_LT(std::abs(std::abs(glm::dot(fit.q, T.q)) - 1), 1e-12);
  }
}

TEST(LayoutCalibration, WrittenLayoutIsWhatTrackingReads) {
  const DefaultData d = tracking::LoadDefaultData();
  const TagLayout truth = Perturbed(d.tracking.can, 0);
  const auto capture =
      Project(d.tracking.camera, truth, CameraObjectPoses(CaptureObject::kCan, d, 12), 0.2);
  auto r = CalibrateLayout(
      {d.tracking.camera, d.tracking.can, 0, ObjectFrame::kReferenceTag, d.tracking.pose}, capture,
      Settings());
  ASSERT_TRUE(r) << r.error().message();
  const auto path = std::filesystem::temp_directory_path() /
                    ("kobito_layout_written_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << LayoutToml(*r, "measured\nin a test");
  auto read = tracking::LoadTagLayout(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(read) << read.error().message();
  EXPECT_EQ(read->name, "can");
  EXPECT_EQ(read->family, "tag36h11");
  ASSERT_EQ(read->tags.size(), r->layout.tags.size());
  for (size_t i = 0; i < read->tags.size(); ++i) {
    EXPECT_EQ(read->tags[i].id, r->layout.tags[i].id);
    EXPECT_EQ(read->tags[i].size_m, r->layout.tags[i].size_m);
    EXPECT_LT(glm::length(read->tags[i].T_object_tag.p - r->layout.tags[i].T_object_tag.p), 1e-7);
    EXPECT_LT(
        tracking::AngleBetween(read->tags[i].T_object_tag.q, r->layout.tags[i].T_object_tag.q),
        1e-7);  // AngleBetween's own resolution
  }
}

}  // namespace
}  // namespace kobito::calibration
