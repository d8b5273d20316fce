// `kobito calibrate layout` and `kobito calibrate check` as a technician runs them: a recorded tag
// track, a folder of rendered images or the synthetic scene in, a layout file out that tracking
// reads; captures that cannot work refused with what to capture next and nothing written; a site
// file checked.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "../run_kobito.hpp"
#include "kobito/calibration/synthetic_capture.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "layout_fixture.hpp"

namespace kobito::calibration {
namespace {

using test_support::Output;
using test_support::RunKobito;

class CalibrateLayoutCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("kobito_calibrate_cli_" +
            std::string(testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A tag track of the can (really laid out as `truth`) along the synthetic capture motion,
  // corners projected with 0.2 px noise; `keep` filters each frame's detections.
  std::filesystem::path RecordCan(const TagLayout& truth,
                                  const std::function<void(tracking::TagTrackFrame&)>& edit = {}) {
    const tracking::DefaultData d = tracking::LoadDefaultData();
    const auto path = dir_ / "capture.ktt";
    auto writer = tracking::TagTrackWriter::Create(path, tracking::HeaderFor(d.tracking));
    EXPECT_TRUE(writer) << writer.error().message();
    std::mt19937 rng(3);
    const auto views = CaptureMotion(CaptureObject::kCan, DefaultLayoutDef().synthetic,
                                     tracking::TableTop(d.world));
    for (size_t k = 0; k < views.size(); ++k) {
      tracking::TagTrackFrame f{std::int64_t(k), StampNs(k) * 33'333'333, 1280, 720, true, {}};
      tracking::AppendSyntheticDetections(
          d.tracking.camera, truth,
          tracking::Inverse(views[k].T_table_camera) * views[k].T_table_can, 0.2, rng,
          f.detections);
      if (edit) edit(f);
      EXPECT_TRUE(writer->Append(f));
    }
    return path;
  }

  // `truth` as the synthetic scene's can (`--synthetic-truth`).
  std::filesystem::path TruthFile(const TagLayout& truth) {
    LayoutCalibration file;
    file.layout = truth;
    file.tags.resize(truth.tags.size());
    const auto path = dir_ / "truth.toml";
    std::ofstream(path) << LayoutToml(file, "the can as the synthetic scene draws it");
    return path;
  }
  // `calibrate layout` of the can rendered as `truth`, 12 views, writing dir_/can_tags.toml.
  Output CalibrateRendered(const TagLayout& truth, const std::string& more = "") {
    return RunKobito(fmt::format(
        "calibrate layout --object can --source synthetic --frames 12 --synthetic-truth {} "
        "--force --out {} {}",
        TruthFile(truth).string(), (dir_ / "can_tags.toml").string(), more));
  }

  std::filesystem::path dir_;
};

// The truth as the calibration places it by default: fitted onto the nominal layout.
TagLayout NominalFit(const TagLayout& nominal, const TagLayout& truth) {
  auto placed =
      InObjectFrame({{}, nominal, nominal.tags[0].id, ObjectFrame::kNominalFit, {}}, truth);
  EXPECT_TRUE(placed) << placed.error().message();
  return *placed;
}

TEST_F(CalibrateLayoutCli, LayoutFromATagTrackIsWrittenAsTrackingReadsIt) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  const TagLayout truth = Perturbed(d.tracking.can, 0);
  const auto track = RecordCan(truth);
  const auto out = dir_ / "can_tags.toml";
  Output r =
      RunKobito(fmt::format("calibrate layout --object can --source {} --out {} --reference 0",
                            track.string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text, std::regex(R"(can layout: 2\d of 24 frames used, reference tag 0, RMS 0\.2\d\d px)")))
      << r.text;
  EXPECT_NE(r.text.find("  tag  views  rms px  max px  moved mm  turned deg\n"), std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("wrote " + out.string()), std::string::npos) << r.text;
  auto layout = tracking::LoadTagLayout(out);
  ASSERT_TRUE(layout) << layout.error().message();
  const Worst w = Compare(*layout, truth);
  EXPECT_LT(w.mm, 1.0);
  EXPECT_LT(w.deg, 0.5);
  EXPECT_FALSE(std::filesystem::exists(out.string() + ".partial"));
}

TEST_F(CalibrateLayoutCli, TagNeverSeenWithTheOthersIsRefusedAndNothingIsWritten) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  const auto track = RecordCan(d.tracking.can, [](tracking::TagTrackFrame& f) {
    if (std::ranges::count(f.detections, 4, &tracking::TagDetection::id))
      std::erase_if(f.detections, [](const auto& det) { return det.id != 4; });
  });
  const auto out = dir_ / "can_tags.toml";
  std::ofstream(out) << "the technician's own file\n";
  // --force lets a good calibration replace it; this one is refused and leaves it alone.
  Output r = RunKobito(fmt::format("calibrate layout --object can --source {} --force --out {}",
                                   track.string(), out.string()));
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("kobito calibrate layout: can layout: tag 4 was seen in "),
            std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("capture frames that show tag 4 together with at least one of tags 0, 1, "
                        "2, 3\n"),
            std::string::npos)
      << r.text;
  std::ifstream in(out);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "the technician's own file\n");
  EXPECT_FALSE(std::filesystem::exists(out.string() + ".partial"));
}

TEST_F(CalibrateLayoutCli, TooFewFramesIsRefused) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  const auto track = RecordCan(d.tracking.can, [](tracking::TagTrackFrame& f) {
    if (f.frame >= 4) f.detections.clear();
  });
  const auto out = dir_ / "can_tags.toml";
  Output r = RunKobito(fmt::format("calibrate layout --object can --source {} --out {}",
                                   track.string(), out.string()));
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("frames show two or more of its tags (at least 5 are needed): capture "
                        "more frames"),
            std::string::npos)
      << r.text;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(CalibrateLayoutCli, UnknownObjectMissingSourceAndMissingFolderAreBadInput) {
  Output r = RunKobito("calibrate layout --object chair --source synthetic --out x.toml");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  r = RunKobito(fmt::format("calibrate layout --object can --source {} --out {}",
                            (dir_ / "none").string(), (dir_ / "x.toml").string()));
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find((dir_ / "none").string() + ": no such file or folder"), std::string::npos)
      << r.text;
  r = RunKobito(fmt::format("calibrate layout --object can --source synthetic --out {}",
                            (dir_ / "no" / "x.toml").string()));
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("--out " + (dir_ / "no" / "x.toml").string() + ": no folder " +
                        (dir_ / "no").string() + " to write into"),
            std::string::npos)
      << r.text;
}

TEST_F(CalibrateLayoutCli, SyntheticCaptureIsRenderedDetectedAndRecoversTheRenderedLayout) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  LayoutCalibration truth;
  truth.layout = Perturbed(d.tracking.can, 0);
  truth.tags.resize(truth.layout.tags.size());
  const auto truth_file = dir_ / "truth.toml";
  std::ofstream(truth_file) << LayoutToml(truth, "the can as the synthetic scene draws it");
  const auto out = dir_ / "can_tags.toml";
  Output r = RunKobito(fmt::format(
      "calibrate layout --object can --source synthetic --frames 12 --synthetic-truth {} --out {}",
      truth_file.string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text, std::regex(R"(vs the synthetic truth: every tag within 0\.\d+ mm and 0\.\d+ deg)")))
      << r.text;
  auto layout = tracking::LoadTagLayout(out);
  ASSERT_TRUE(layout) << layout.error().message();
  const Worst w = Compare(*layout, NominalFit(d.tracking.can, truth.layout));
  EXPECT_LT(w.mm, 1.0);
  EXPECT_LT(w.deg, 0.5);
}

TEST_F(CalibrateLayoutCli, LayoutFromAFolderOfImages) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  tracking::TrackingConfig scene = d.tracking;
  scene.can = Perturbed(d.tracking.can, 0);
  auto renderer = tracking::SceneRenderer::Create(scene, d.scene.look, tracking::TableTop(d.world));
  ASSERT_TRUE(renderer) << renderer.error().message();
  SyntheticCaptureDef motion = DefaultLayoutDef().synthetic;
  motion.frames = 12;
  const auto views = CaptureMotion(CaptureObject::kCan, motion, tracking::TableTop(d.world));
  std::filesystem::create_directories(dir_ / "images");
  for (size_t k = 0; k < views.size(); ++k) {
    tracking::GrayImage image = renderer->Render(views[k], 100 + k);
    ASSERT_TRUE(cv::imwrite((dir_ / "images" / fmt::format("view_{:02}.png", k)).string(),
                            cv::Mat(image.height, image.width, CV_8UC1, image.pixels.data())));
  }
  const auto out = dir_ / "can_tags.toml";
  Output r = RunKobito(fmt::format("calibrate layout --object can --source {} --out {}",
                                   (dir_ / "images").string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_NE(r.text.find("can layout: 12 of 12 frames used"), std::string::npos) << r.text;
  auto layout = tracking::LoadTagLayout(out);
  ASSERT_TRUE(layout) << layout.error().message();
  const Worst w = Compare(*layout, NominalFit(d.tracking.can, scene.can));
  std::printf("can from 12 rendered images: worst tag %.3f mm, %.3f deg from the truth\n", w.mm,
              w.deg);
  EXPECT_LT(w.mm, 1.0);
  EXPECT_LT(w.deg, 0.5);
}

TEST_F(CalibrateLayoutCli, CheckPrintsTheDefaultSiteCalibration) {
  const std::string site = (DefaultDataDir() / "site_calibration.toml").string();
  Output r = RunKobito("calibrate check " + site + " --camera-size 1280x720");
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_NE(r.text.find("site calibration " + site + "\n  site: default (synthetic scene)\n"),
            std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("  camera: card 'synthetic', serial '', 1280x720 px\n"), std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("fx 910.00 fy 910.00 cx 641.30 cy 357.80 px"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("can_tags.toml: 5 tags of tag36h11 (ids 0, 1, 2, 3, 4)"), std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("  display: monitor 0, windowed, rotation 0 deg, mirror none, mapping fit, "
                        "latency not measured\n  actuator: none\nok\n"),
            std::string::npos)
      << r.text;

  r = RunKobito("calibrate check " + site + " --camera-size 1920x1080");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("camera.image_size_px: calibrated at 1280x720 but the camera in use "
                        "delivers 1920x1080"),
            std::string::npos)
      << r.text;
  r = RunKobito("calibrate check " + site + " --camera-card 'USB Camera'");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("calibrated with camera 'synthetic' but the camera in use is 'USB Camera'"),
            std::string::npos)
      << r.text;
  r = RunKobito("calibrate check " + site + " --camera-size 1280");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("--camera-size: '1280' is not WIDTHxHEIGHT"), std::string::npos) << r.text;
}

TEST_F(CalibrateLayoutCli, AMisplacedFirstTagNoLongerCarriesTheCanFrame) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  // The first tag (the top's) stuck 3 mm off and turned 1.5 deg; the others where they belong.
  TagLayout truth = d.tracking.can;
  Pose& top = truth.tags[0].T_object_tag;
  top.p += top.q * glm::dvec3(3e-3, 0, 0);
  top.q = glm::normalize(top.q * glm::angleAxis(glm::radians(1.5), glm::dvec3(0, 0, 1)));
  Output r = CalibrateRendered(truth);
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_NE(r.text.find("can layout: 12 of 12 frames used, frame fitted onto all 5 nominal tags"),
            std::string::npos)
      << r.text;
  auto layout = tracking::LoadTagLayout(dir_ / "can_tags.toml");
  ASSERT_TRUE(layout) << layout.error().message();
  const Worst frame = Compare(*layout, NominalFit(d.tracking.can, truth));
  std::printf("misplaced first tag: can frame within %.3f mm, %.3f deg of the nominal fit\n",
              frame.mm, frame.deg);
  EXPECT_LT(frame.mm, 0.5);
  EXPECT_LT(frame.deg, 0.2);
  // The well-placed tags are reported near their nominal poses, the misplaced one as moved.
  TagLayout others = *layout, nominal_others = d.tracking.can;
  others.tags.erase(others.tags.begin());
  nominal_others.tags.erase(nominal_others.tags.begin());
  const Worst fit = Compare(others, nominal_others);
  EXPECT_LT(fit.mm, 1.5);
  EXPECT_LT(fit.deg, 0.75);

  // Tied to the misplaced tag (the old default), every other tag seems moved and turned.
  r = CalibrateRendered(truth, "--reference 0 --force");  // over the first run's file
  ASSERT_EQ(r.exit_code, 0) << r.text;
  layout = tracking::LoadTagLayout(dir_ / "can_tags.toml");
  ASSERT_TRUE(layout) << layout.error().message();
  others = *layout;
  others.tags.erase(others.tags.begin());
  const Worst tied = Compare(others, nominal_others);
  std::printf(
      "other tags off the nominal: %.2f mm, %.2f deg fitted; %.2f mm, %.2f deg tied to "
      "tag 0\n",
      fit.mm, fit.deg, tied.mm, tied.deg);
  EXPECT_GT(tied.mm, 2.5);
  EXPECT_GT(tied.deg, 1.2);
}

TEST_F(CalibrateLayoutCli, ATagSizeSevenPercentOffIsReportedWithTheSizeThatFits) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  TagLayout truth = d.tracking.can;  // printed at 93 %: 55.8 mm, the layout says 60 mm
  for (TagPlacement& t : truth.tags) t.size_m = 0.0558;
  Output r = CalibrateRendered(truth);
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text, std::regex(R"(kobito calibrate layout: can layout: tags on opposite faces measure )"
                         R"(8[56]\.\d\d mm apart)")))
      << r.text;
  EXPECT_NE(r.text.find("mm apart but the cube's edge is 80.00 mm (world.toml can_size_m, more "
                        "than 1 % off): the tag size in the layout is wrong; the tags are 55.8 mm, "
                        "not 60.0 mm: set size_m = 0.0558 in the layout"),
            std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("Nothing written"), std::string::npos) << r.text;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "can_tags.toml"));
}

TEST_F(CalibrateLayoutCli, TagsOnOtherFacesThanTheLayoutSaysAreRefused) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  // The front and right tags stuck on each other's faces (a forgotten --config for this can).
  TagLayout truth = d.tracking.can;
  std::swap(truth.tags[1].T_object_tag, truth.tags[3].T_object_tag);
  const auto out = dir_ / "can_tags.toml";
  std::ofstream(out) << "the technician's own file\n";
  Output r = CalibrateRendered(truth, "--force");  // refused by the check, not the output rule
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_TRUE(std::regex_search(
      r.text,
      std::regex(R"(kobito calibrate layout: can layout: tag 1 moved 5\d\.\d mm, turned )"
                 R"(90\.\d deg; tag 3 moved 5\d\.\d mm, turned 90\.\d deg from the nominal )"
                 R"(layout: more than a tag re-stuck by hand \(limits 10 mm, 10 deg: )"
                 R"(layout\.toml \[checks\]\)\. The tags probably sit elsewhere than the )"
                 R"(layout says \(other faces, other ids\), or the layout is another )"
                 R"(object's \(a forgotten or wrong --config\?\)\. Nothing written)")))
      << r.text;
  std::ifstream in(out);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "the technician's own file\n");
  EXPECT_FALSE(std::filesystem::exists(out.string() + ".partial"));

  r = CalibrateRendered(truth, "--accept-large-changes --force");
  EXPECT_EQ(r.exit_code, 0) << r.text;
  EXPECT_NE(r.text.find("(written: --accept-large-changes)"), std::string::npos) << r.text;
  auto layout = tracking::LoadTagLayout(out);
  ASSERT_TRUE(layout) << layout.error().message();
  EXPECT_LT(Compare(*layout, NominalFit(d.tracking.can, truth)).mm, 0.5);
}

}  // namespace
}  // namespace kobito::calibration
