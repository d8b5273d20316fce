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
  std::filesystem::path RecordCan(const tracking::TagLayout& truth,
                                  const std::function<void(tracking::TagTrackFrame&)>& edit = {}) {
    const tracking::DefaultData d = tracking::LoadDefaultData();
    const auto path = dir_ / "capture.ktt";
    auto writer = tracking::TagTrackWriter::Create(path, tracking::HeaderFor(d.tracking));
    EXPECT_TRUE(writer) << writer.error().message();
    std::mt19937 rng(3);
    const auto views =
        CaptureMotion(CaptureObject::kCan, SyntheticCaptureDef{}, tracking::TableTop(d.world));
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

  std::filesystem::path dir_;
};

TEST_F(CalibrateLayoutCli, LayoutFromATagTrackIsWrittenAsTrackingReadsIt) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  const tracking::TagLayout truth = Perturbed(d.tracking.can, 0);
  const auto track = RecordCan(truth);
  const auto out = dir_ / "can_tags.toml";
  Output r = RunKobito(fmt::format("calibrate layout --object can --source {} --out {}",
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
  const Worst w = Compare(*layout, truth.layout);
  EXPECT_LT(w.mm, 1.0);
  EXPECT_LT(w.deg, 0.5);
}

TEST_F(CalibrateLayoutCli, LayoutFromAFolderOfImages) {
  const tracking::DefaultData d = tracking::LoadDefaultData();
  tracking::TrackingDef scene = d.tracking;
  scene.can = Perturbed(d.tracking.can, 0);
  auto renderer = tracking::SceneRenderer::Create(scene, d.scene.look, tracking::TableTop(d.world));
  ASSERT_TRUE(renderer) << renderer.error().message();
  SyntheticCaptureDef motion;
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
  const Worst w = Compare(*layout, scene.can);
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

}  // namespace
}  // namespace kobito::calibration
