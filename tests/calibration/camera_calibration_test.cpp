// Camera intrinsics on synthetic board views rendered through a known camera with blur and
// noise: the recovered focal lengths and principal point within 0.5% of the truth, and views
// the calibration never saw reprojected within 0.3 px on average; for the AprilGrid (partly
// outside the image at times) and the chessboard alike. Plus outliers, too few views and the
// YAML file OpenCV and the tracking module read back.
#include "kobito/calibration/camera_calibration.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <opencv2/core.hpp>

#include "fixture.hpp"
#include "kobito/calibration/synthetic_board.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {
namespace {

using Data = DefaultData;
Data Load() { return LoadDefaultData(); }

struct Views {
  std::vector<BoardView> views;
  std::vector<Pose> poses;
};

// `count` scripted views of the board, rendered and detected.
Views RenderViews(const Data& d, BoardKind kind, int count, std::uint32_t seed) {
  const CameraModel& truth = d.synthetic_camera;
  auto renderer = BoardRenderer::Create(d.board, kind, truth, d.def.synthetic.look);
  EXPECT_TRUE(renderer) << renderer.error().message();
  auto detector = BoardDetector::Create(d.board, kind, d.def.edge_margin_px);
  EXPECT_TRUE(detector) << detector.error().message();
  Views out;
  out.poses = ScriptedBoardPoses(truth, d.board, kind, count, seed);
  for (size_t i = 0; i < out.poses.size(); ++i)
    out.views.push_back(detector->Detect(renderer->Render(out.poses[i], seed * 1000 + i)));
  return out;
}

struct Accuracy {
  double worst_intrinsic = 0;  // largest relative error of fx, fy, cx, cy
  double held_out_mean_px = 0;
  double held_out_truth_px = 0;  // the same, against the true projections rather than detections
};

// The calibration against the truth, and on views it was not computed from: the board pose
// fitted through the calibrated camera, the mean error of the detected points, and of the
// true projections of every board point.
Accuracy Check(const Data& d, BoardKind kind, const CameraCalibration& result,
               const Views& held_out) {
  const CameraModel& t = d.synthetic_camera;
  const CameraModel& c = result.camera;
  Accuracy a;
  for (auto [est, truth] :
       {std::pair{c.fx_px, t.fx_px}, {c.fy_px, t.fy_px}, {c.cx_px, t.cx_px}, {c.cy_px, t.cy_px}})
    a.worst_intrinsic = std::max(a.worst_intrinsic, std::abs(est - truth) / truth);
  double sum = 0, sum_truth = 0;
  int n = 0, n_truth = 0;
  const auto points = BoardPoints(d.board, kind);
  for (size_t i = 0; i < held_out.views.size(); ++i) {
    const BoardView& v = held_out.views[i];
    if (v.size() < 16) continue;
    auto fit = FitBoard(c, v);
    EXPECT_TRUE(fit) << fit.error().message();
    sum += fit->mean_px * double(v.size());
    n += int(v.size());
    // Every board point in view: where the calibrated camera puts it vs. where the nearest
    // board point truly is (a chessboard's corners may be found in reverse order).
    std::vector<glm::dvec2> truth_px;
    for (const glm::dvec3& p : points)
      truth_px.push_back(tracking::Project(t, held_out.poses[i] * p));
    for (const glm::dvec3& p : points) {
      const glm::dvec2 px = tracking::Project(c, fit->T_camera_board * p);
      if (px.x < 0 || px.y < 0 || px.x > t.width_px - 1 || px.y > t.height_px - 1) continue;
      double nearest = 1e9;
      for (const glm::dvec2& q : truth_px) nearest = std::min(nearest, glm::length(px - q));
      sum_truth += nearest;
      ++n_truth;
    }
  }
  a.held_out_mean_px = sum / std::max(n, 1);
  a.held_out_truth_px = sum_truth / std::max(n_truth, 1);
  return a;
}

void ExpectAccurate(BoardKind kind, int views) {
  const Data d = Load();
  const Views train = RenderViews(d, kind, views, 7);
  const Views held_out = RenderViews(d, kind, 6, 99);
  const CameraModel& t = d.synthetic_camera;
  auto result = CalibrateCamera(train.views, kind, t.width_px, t.height_px, d.def.solve);
  ASSERT_TRUE(result) << result.error().message();
  const Accuracy a = Check(d, kind, *result, held_out);
  const CameraModel& c = result->camera;
  std::printf(
      "%s: %zu of %d views used, rms %.3f px; fx %.2f (%.2f) fy %.2f (%.2f) cx %.2f (%.2f) "
      "cy %.2f (%.2f); k1 %.4f (%.4f); worst %.3f%%; held-out mean %.3f px, vs truth %.3f px\n",
      std::string(BoardName(kind)).c_str(), result->used_views.size(), views, result->rms_px,
      c.fx_px, t.fx_px, c.fy_px, t.fy_px, c.cx_px, t.cx_px, c.cy_px, t.cy_px, c.distortion[0],
      t.distortion[0], 100 * a.worst_intrinsic, a.held_out_mean_px, a.held_out_truth_px);
  EXPECT_LT(a.worst_intrinsic, 0.005);
  EXPECT_LT(a.held_out_mean_px, 0.3);
  EXPECT_LT(a.held_out_truth_px, 0.3);
  // One standard deviation is reported and of the size of the errors it describes.
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(result->std_dev[i], 0.0);
    EXPECT_LT(result->std_dev[i], 2.0);
  }
}

TEST(CameraCalibration, AprilGridRecoversTheCameraWithinHalfAPercent) {
  ExpectAccurate(BoardKind::kAprilGrid, 14);
}

TEST(CameraCalibration, ChessboardRecoversTheCameraWithinHalfAPercent) {
  ExpectAccurate(BoardKind::kChessboard, 14);
}

// Views from projected points (no rendering), 0.1 px of noise.
std::vector<BoardView> Projected(const Data& d, int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<BoardView> views;
  for (const Pose& T :
       ScriptedBoardPoses(d.synthetic_camera, d.board, BoardKind::kAprilGrid, count, seed))
    views.push_back(ProjectedView(d.synthetic_camera, d.board, BoardKind::kAprilGrid, T, 0.1, rng));
  return views;
}

TEST(CameraCalibration, AViewThatDoesNotFitIsRejectedAndTheRestSolvedAgain) {
  const Data d = Load();
  std::vector<BoardView> views = Projected(d, 14, 3);
  // View 5: the board moved during the exposure, its points smeared by 3 px.
  std::mt19937 rng(1);
  std::normal_distribution<double> smear(0.0, 3.0);
  for (glm::dvec2& p : views[5].image_px) p += glm::dvec2(smear(rng), smear(rng));
  const CameraModel& t = d.synthetic_camera;
  auto result = CalibrateCamera(views, BoardKind::kAprilGrid, t.width_px, t.height_px, d.def.solve);
  ASSERT_TRUE(result) << result.error().message();
  EXPECT_EQ(result->rejected_views, std::vector<int>{5});
  ASSERT_EQ(result->rejected_rms_px.size(), 1u);
  EXPECT_GT(result->rejected_rms_px[0], 2.0);
  EXPECT_EQ(result->used_views.size(), 13u);
  EXPECT_EQ(std::ranges::find(result->used_views, 5), result->used_views.end());
  EXPECT_LT(result->rms_px, 0.2);
  EXPECT_NEAR(result->camera.fx_px, t.fx_px, 0.005 * t.fx_px);
}

TEST(CameraCalibration, ATagFarOffTheRestIsDroppedFromItsViewAndTheViewKept) {
  const Data d = Load();
  std::vector<BoardView> views = Projected(d, 14, 3);
  // View 4: its first tag lifts off the board, its corners 2-3 px from where they belong.
  BoardView& v = views[4];
  const int tag = v.point_ids[0] / 4;
  for (size_t k = 0; k < v.size() && v.point_ids[k] / 4 == tag; ++k)
    v.image_px[k] += glm::dvec2(2.5, -1.5);
  const CameraModel& t = d.synthetic_camera;
  auto result = CalibrateCamera(views, BoardKind::kAprilGrid, t.width_px, t.height_px, d.def.solve);
  ASSERT_TRUE(result) << result.error().message();
  ASSERT_EQ(result->rejected_tags.size(), 1u);
  EXPECT_EQ(result->rejected_tags[0].view, 4);
  EXPECT_EQ(result->rejected_tags[0].id, tag);
  EXPECT_GT(result->rejected_tags[0].rms_px, 2.0);
  EXPECT_TRUE(result->rejected_views.empty());
  EXPECT_EQ(result->used_views.size(), 14u);
  EXPECT_LT(result->rms_px, 0.2);
  EXPECT_NEAR(result->camera.fx_px, t.fx_px, 0.001 * t.fx_px);
  EXPECT_NEAR(result->camera.fy_px, t.fy_px, 0.001 * t.fy_px);
}

TEST(CameraCalibration, ABoardFileThatDoesNotMatchTheViewsIsRefusedWithWhatToCheck) {
  const Data d = Load();
  // Views of the 5x7 board matched against a 4x6 board file: ids 0-23 are on both, in other
  // places. Every view fits as badly as the others, so none is an outlier to them.
  BoardDef small = d.board;
  small.aprilgrid.rows = 4, small.aprilgrid.cols = 6;
  const auto small_points = BoardPoints(small, BoardKind::kAprilGrid);
  std::vector<BoardView> views;
  for (const BoardView& v : Projected(d, 14, 3)) {
    BoardView& w = views.emplace_back();
    for (size_t k = 0; k < v.size(); ++k)
      if (size_t(v.point_ids[k]) < small_points.size()) {
        w.point_ids.push_back(v.point_ids[k]);
        w.image_px.push_back(v.image_px[k]);
        w.board_m.push_back(small_points[size_t(v.point_ids[k])]);
      }
  }
  const CameraModel& t = d.synthetic_camera;
  auto result = CalibrateCamera(views, BoardKind::kAprilGrid, t.width_px, t.height_px, d.def.solve);
  ASSERT_FALSE(result) << "fx " << result->camera.fx_px << ", rms " << result->rms_px;
  EXPECT_EQ(result.error().where, kBoardFileWhere);
  const std::string& m = result.error().what;
  EXPECT_TRUE(
      m.starts_with("the board in the images does not fit it: the best fit over 14 views "
                    "leaves "))
      << m;
  EXPECT_NE(m.find(" px RMS reprojection error (limit 1.5 px). Check its rows, cols, first_id, "
                   "tag_size_m and spacing_m against the print"),
            std::string::npos)
      << m;
}

// Scripted poses moved sideways by 20-45 % of the image, towards an edge or a corner in turn:
// the board overhangs the image border and tags touch it.
std::vector<Pose> OverhangingPoses(const Data& d, int count, std::uint32_t seed) {
  const CameraModel& c = d.synthetic_camera;
  std::vector<Pose> poses = ScriptedBoardPoses(c, d.board, BoardKind::kAprilGrid, count, seed);
  constexpr glm::dvec2 kDirections[] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                        {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  for (size_t i = 0; i < poses.size(); ++i) {
    const glm::dvec2 dir = kDirections[(i / 2) % 8];
    const double shift = 0.2 + 0.05 * double(i % 6), z = poses[i].p.z;
    poses[i].p.x += dir.x * shift * z * c.width_px / c.fx_px;
    poses[i].p.y += dir.y * shift * z * c.height_px / c.fy_px;
  }
  return poses;
}

// The calibration from `images` found with `edge_margin_px`, its fx and fy error in percent.
glm::dvec2 FocalErrorPercent(const Data& d, std::span<const tracking::GrayImage> images,
                             double edge_margin_px, const SolveSettings& solve, int& edge_tags) {
  const CameraModel& t = d.synthetic_camera;
  auto detector = BoardDetector::Create(d.board, BoardKind::kAprilGrid, edge_margin_px);
  EXPECT_TRUE(detector) << detector.error().message();
  std::vector<BoardView> views;
  edge_tags = 0;
  for (const tracking::GrayImage& image : images) {
    const BoardView& v = views.emplace_back(detector->Detect(image));
    edge_tags += v.edge_tags;
    // Every corner used is clear of the border by the margin.
    for (const glm::dvec2& p : v.image_px) {
      EXPECT_GE(std::min(p.x, p.y), edge_margin_px);
      EXPECT_LE(p.x, t.width_px - 1 - edge_margin_px);
      EXPECT_LE(p.y, t.height_px - 1 - edge_margin_px);
    }
  }
  auto result = CalibrateCamera(views, BoardKind::kAprilGrid, t.width_px, t.height_px, solve);
  EXPECT_TRUE(result) << result.error().message();
  if (!result) return glm::dvec2(100);
  return 100.0 * glm::dvec2(result->camera.fx_px / t.fx_px - 1, result->camera.fy_px / t.fy_px - 1);
}

TEST(CameraCalibration, AprilGridWithTagsAtTheImageEdgesWithinATenthOfAPercent) {
  const Data d = Load();
  auto renderer = BoardRenderer::Create(d.board, BoardKind::kAprilGrid, d.synthetic_camera,
                                        d.def.synthetic.look);
  ASSERT_TRUE(renderer) << renderer.error().message();
  std::vector<tracking::GrayImage> images;
  const std::vector<Pose> poses = OverhangingPoses(d, 14, 5);
  for (size_t i = 0; i < poses.size(); ++i) images.push_back(renderer->Render(poses[i], 500 + i));

  // Before: every tag found used, no tag judged on its own.
  SolveSettings keep_tags = d.def.solve;
  keep_tags.tag_outlier_min_px = 1e6;
  int found_at_edge = 0, left_out = 0;
  const glm::dvec2 before = FocalErrorPercent(d, images, 0.0, keep_tags, found_at_edge);
  const glm::dvec2 after =
      FocalErrorPercent(d, images, d.def.edge_margin_px, d.def.solve, left_out);
  std::printf(
      "tags at the image edge: fx %+.3f%%, fy %+.3f%% with them; %+.3f%%, %+.3f%% without "
      "the %d within %.0f px of the border and the outlier tags\n",
      before.x, before.y, after.x, after.y, left_out, d.def.edge_margin_px);
  EXPECT_GE(left_out, 5);  // the views do put tags on the border
  EXPECT_LT(std::abs(after.x), 0.1);
  EXPECT_LT(std::abs(after.y), 0.1);
}

TEST(CameraCalibration, TooFewViewsSaysHowManyMoreToCapture) {
  const Data d = Load();
  std::vector<BoardView> views = Projected(d, 6, 3);
  views[2].point_ids.resize(3), views[2].image_px.resize(3), views[2].board_m.resize(3);
  auto result = CalibrateCamera(views, BoardKind::kAprilGrid, 640, 480, d.def.solve);
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().message(),
            "calibration: 5 usable views of the board, 8 needed: capture 3 more");
  EXPECT_FALSE(CalibrateCamera({}, BoardKind::kAprilGrid, 640, 480, d.def.solve));
}

TEST(CameraCalibration, YamlIsReadBackByOpenCvAndByTheTracker) {
  const Data d = Load();
  const CameraModel& t = d.synthetic_camera;
  auto result = CalibrateCamera(Projected(d, 10, 5), BoardKind::kAprilGrid, t.width_px, t.height_px,
                                d.def.solve);
  ASSERT_TRUE(result) << result.error().message();
  const std::string yaml = CameraYaml(*result, "aprilgrid 5x7", "2024-05-01T10:00:00Z");
  const auto file = std::filesystem::temp_directory_path() /
                    ("kobito_camera_yaml_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << yaml;

  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  EXPECT_EQ(K.at<double>(0, 0), result->camera.fx_px);
  EXPECT_EQ(K.at<double>(1, 2), result->camera.cy_px);
  EXPECT_EQ(D.total(), 5u);
  EXPECT_EQ(int(fs["image_width"]), 640);
  EXPECT_EQ(int(fs["image_height"]), 480);
  EXPECT_EQ(double(fs["rms"]), result->rms_px);
  EXPECT_EQ(std::string(fs["date"]), "2024-05-01T10:00:00Z");
  EXPECT_EQ(std::string(fs["board"]), "aprilgrid 5x7");
  EXPECT_EQ(int(fs["views"]), 10);

  auto camera = tracking::LoadCameraModel(file);
  ASSERT_TRUE(camera) << camera.error().message();
  EXPECT_EQ(camera->fx_px, result->camera.fx_px);
  EXPECT_EQ(camera->fy_px, result->camera.fy_px);
  EXPECT_EQ(camera->cx_px, result->camera.cx_px);
  EXPECT_EQ(camera->cy_px, result->camera.cy_px);
  EXPECT_EQ(camera->distortion, result->camera.distortion);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace kobito::calibration
