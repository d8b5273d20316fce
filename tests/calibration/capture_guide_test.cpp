// Live capture guidance on synthetic sequences of board views: frames are kept when sharp,
// still and new; the missing regions, distances and tilts are named until a scripted session
// covers them all.
#include "kobito/calibration/capture_guide.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <glm/trigonometric.hpp>

#include "fixture.hpp"
#include "kobito/calibration/synthetic_board.hpp"

namespace kobito::calibration {

void PrintTo(Verdict v, std::ostream* os) {
  constexpr const char* kNames[] = {"no board", "blurred", "moving", "not new", "captured"};
  *os << kNames[int(v)];
}

namespace {

struct Session {
  DefaultData d = LoadDefaultData();
  const CameraModel& camera = d.synthetic_camera;
  CaptureGuide guide{d.def.capture, d.board, BoardKind::kAprilGrid, camera.width_px,
                     camera.height_px};
  std::mt19937 rng{4};
  double sharp = 500;  // above min_sharpness

  BoardView View(const Pose& T) {
    return ProjectedView(camera, d.board, BoardKind::kAprilGrid, T, 0.05, rng);
  }
  FrameCheck Offer(const Pose& T) { return guide.Offer(View(T), sharp); }
};

// The board facing the camera, its centre `depth_m` ahead, offset by `offset_m` (camera x, y).
Pose Facing(const DefaultData& d, double depth_m, glm::dvec2 offset_m = {0, 0},
            const glm::dquat& q = glm::dquat(1, 0, 0, 0)) {
  const AprilGridDef& g = d.board.aprilgrid;
  const glm::dvec3 centre_b{(g.TagCentre(0, 0) + g.TagCentre(g.rows - 1, g.cols - 1)) / 2.0, 0};
  return {glm::dvec3(offset_m, depth_m) - q * centre_b, q};
}

TEST(CaptureGuide, KeepsTheFirstStillFrameOfAPoseAndOnlyThat) {
  Session s;
  // The board swings in (moving), stops, and stays there.
  std::vector<Verdict> verdicts;
  for (int i = 0; i <= 4; ++i)
    verdicts.push_back(s.Offer(Facing(s.d, 0.45, {0.02 * (4 - i), 0})).verdict);
  for (int i = 0; i < 3; ++i) verdicts.push_back(s.Offer(Facing(s.d, 0.45)).verdict);
  // The first frame has no previous one to be still against.
  EXPECT_EQ(verdicts, (std::vector<Verdict>{Verdict::kMoving, Verdict::kMoving, Verdict::kMoving,
                                            Verdict::kMoving, Verdict::kMoving, Verdict::kCaptured,
                                            Verdict::kNotNew, Verdict::kNotNew}));
  EXPECT_EQ(s.guide.views().size(), 1u);
  const FrameCheck again = s.Offer(Facing(s.d, 0.45));
  EXPECT_LT(again.new_px, 1.0);
  EXPECT_EQ(again.text.substr(0, 18), "already captured (");
}

TEST(CaptureGuide, BlurredOrHalfSeenFramesAreNotCaptured) {
  Session s;
  const Pose T = Facing(s.d, 0.33);
  s.sharp = 100;
  for (int i = 0; i < 2; ++i) {
    const FrameCheck blurred = s.Offer(T);
    EXPECT_EQ(blurred.verdict, Verdict::kBlurred);
    EXPECT_EQ(blurred.text, "blurred (sharpness 100, 250 needed): hold still, focus, light");
  }
  s.sharp = 500;
  BoardView few = s.View(T);
  few.point_ids.resize(12), few.image_px.resize(12), few.board_m.resize(12);
  const FrameCheck cut = s.guide.Offer(few, s.sharp);
  EXPECT_EQ(cut.verdict, Verdict::kNoBoard);
  EXPECT_EQ(cut.text, "too little of the board (12 points, 16 needed)");
  EXPECT_EQ(s.guide.Offer({}, s.sharp).text, "no board in view");
  EXPECT_TRUE(s.guide.views().empty());
}

TEST(CaptureGuide, NamesWhatIsMissingUntilAScriptedSessionCoversIt) {
  Session s;
  EXPECT_EQ(s.guide.Missing(),
            "image regions: top left, top centre-left, top centre-right, top right, middle left, "
            "middle centre-left, middle centre-right, middle right, bottom left, bottom "
            "centre-left, bottom centre-right, bottom right; distances: far, mid-range, near; "
            "tilts: facing the camera, left side nearer, right side nearer, top nearer, bottom "
            "nearer");
  // One frontal view in the middle, mid-range (the board over 60% of the image width): the
  // centre columns, that distance and frontal are done.
  s.Offer(Facing(s.d, 0.33));
  ASSERT_EQ(s.Offer(Facing(s.d, 0.33)).verdict, Verdict::kCaptured);
  EXPECT_EQ(s.guide.Missing(),
            "image regions: top left, top right, middle left, middle right, bottom left, bottom "
            "right; distances: far, near; tilts: left side nearer, right side nearer, top nearer, "
            "bottom nearer");
  // Turned 35 degrees about the vertical axis, left side towards the camera.
  const glm::dquat turn = glm::angleAxis(glm::radians(-35.0), glm::dvec3(0, 1, 0));
  s.Offer(Facing(s.d, 0.33, {0, 0}, turn));
  ASSERT_EQ(s.Offer(Facing(s.d, 0.33, {0, 0}, turn)).verdict, Verdict::kCaptured);
  EXPECT_EQ(s.guide.Missing().find("left side nearer"), std::string::npos) << s.guide.Missing();
  EXPECT_NE(s.guide.Missing().find("right side nearer"), std::string::npos);
  EXPECT_FALSE(s.guide.Complete());

  // The scripted session a technician would do (each pose held for two frames).
  for (const Pose& T : ScriptedBoardPoses(s.camera, s.d.board, BoardKind::kAprilGrid, 30, 11)) {
    s.Offer(T);
    s.Offer(T);
  }
  EXPECT_EQ(s.guide.Missing(), "");
  EXPECT_TRUE(s.guide.Complete());
  EXPECT_GE(int(s.guide.views().size()), s.d.def.capture.enough_views);
  EXPECT_EQ(s.guide.GridText().find('!'), std::string::npos) << s.guide.GridText();
}

TEST(CaptureGuide, CoverageGivesEachRegionsShareOfItsPointsAndTheBinsCaptured) {
  Session s;
  const Coverage none = s.guide.GetCoverage();
  ASSERT_EQ(none.cols, 4);
  ASSERT_EQ(none.rows, 3);
  EXPECT_EQ(none.regions, std::vector<double>(12, 0.0));
  EXPECT_EQ(none.distance_views, (std::array<int, kDistanceBins>{}));
  // A frontal board whose points on the image's right half are cut away.
  const BoardView whole = s.View(Facing(s.d, 0.45));
  BoardView left;
  for (size_t i = 0; i < whole.size(); ++i)
    if (whole.image_px[i].x < s.camera.width_px / 2.0) {
      left.point_ids.push_back(whole.point_ids[i]);
      left.image_px.push_back(whole.image_px[i]);
      left.board_m.push_back(whole.board_m[i]);
    }
  ASSERT_GE(left.size(), 16u);
  s.guide.Add(left);
  const Coverage c = s.guide.GetCoverage();
  for (int row = 0; row < c.rows; ++row)
    for (int col = 0; col < c.cols; ++col) {
      const auto [lo, hi] = s.guide.RegionBounds(col, row);
      const auto n = std::ranges::count_if(left.image_px, [&](const glm::dvec2& p) {
        return p.x >= lo.x && p.x < hi.x && p.y >= lo.y && p.y < hi.y;
      });
      const double share = c.regions[size_t(row * c.cols + col)];
      EXPECT_DOUBLE_EQ(share, std::min(1.0, double(n) / 12.0)) << "region " << col << ", " << row;
      if (col >= 2) {
        EXPECT_EQ(share, 0.0) << "region " << col << ", " << row;
      }
    }
  EXPECT_GT(c.regions[size_t(1 * c.cols + 1)], 0.0);  // the board's middle, left of centre
  EXPECT_EQ(c.tilt_views, (std::array<int, kTiltBins>{1, 0, 0, 0, 0}));
  EXPECT_EQ(c.distance_views[0] + c.distance_views[1] + c.distance_views[2], 1);
  EXPECT_EQ(TiltName(0), "facing the camera");
  EXPECT_EQ(DistanceName(2), "near");
  EXPECT_EQ(s.guide.RegionBounds(3, 2)[1], glm::dvec2(s.camera.width_px, s.camera.height_px));
}

TEST(CaptureGuide, SharpnessSeparatesFocusedFromBlurredImages) {
  DefaultData d = LoadDefaultData();
  BoardLook look = d.def.synthetic.look;
  const Pose T = Facing(d, 0.33);
  auto detector = BoardDetector::Create(d.board, BoardKind::kAprilGrid, d.def.edge_margin_px);
  look.blur_sigma_px = {0.8, 0.8};
  const auto sharp =
      BoardRenderer::Create(d.board, BoardKind::kAprilGrid, d.synthetic_camera, look)->Render(T, 1);
  look.blur_sigma_px = {2.0, 2.0};
  const auto blurred =
      BoardRenderer::Create(d.board, BoardKind::kAprilGrid, d.synthetic_camera, look)->Render(T, 1);
  const BoardView view = detector->Detect(sharp);
  ASSERT_GE(view.size(), 100u);
  const double a = Sharpness(sharp, view), b = Sharpness(blurred, view);
  std::printf("sharpness: focused %.0f, blurred (sigma 2 px) %.0f\n", a, b);
  EXPECT_GT(a, d.def.capture.min_sharpness);
  EXPECT_LT(b, d.def.capture.min_sharpness);
}

}  // namespace
}  // namespace kobito::calibration
