// File and synthetic frame sources: frames in order with stamps, sizes checked, clear errors.
#include "kobito/tracking/frame_source.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "fixture.hpp"

namespace kobito::tracking {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() /
           ("kobito_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

cv::Mat AsMat(const GrayImage& im) {
  return cv::Mat(im.height, im.width, CV_8UC1, const_cast<std::uint8_t*>(im.pixels.data())).clone();
}

TEST(FrameSource, SyntheticFramesCarryStampsAndTruth) {
  DefaultData d = LoadDefaultData();
  auto source = OpenSyntheticSource(d.tracking, d.scene, TableTop(d.world), 5'000'000'000);
  ASSERT_TRUE(source) << source.error().message();
  Frame f;
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
  EXPECT_EQ(f.index, 1);
  EXPECT_EQ(f.stamp_ns, 5'000'000'000 + 33'333'333);
  EXPECT_EQ(f.image.width, 1280);
  ASSERT_TRUE((*source)->truth());
  EXPECT_EQ((*source)->truth()->T_table_can.p,
            ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 1).T_table_can.p);
}

// `kobito demo` places the can itself; the frame is then what the renderer draws for the
// scripted camera and that can, with the frame's noise seed, byte for byte.
TEST(FrameSource, SyntheticCanPoseSetFromOutsideIsRendered) {
  DefaultData d = LoadDefaultData();
  auto source = OpenSyntheticSource(d.tracking, d.scene, TableTop(d.world), 0);
  ASSERT_TRUE(source) << source.error().message();
  Frame f;
  ASSERT_TRUE((*source)->Next(f));
  const Pose lifted{{0.1, 0.12, -0.05}, glm::angleAxis(0.3, glm::dvec3(0, 1, 0))};
  (*source)->SetCanPose(lifted);
  ASSERT_TRUE((*source)->Next(f));
  ASSERT_TRUE((*source)->truth());
  EXPECT_EQ((*source)->truth()->T_table_can.p, lifted.p);
  SceneTruth truth = ScriptedTruth(d.scene.motion, d.tracking.can_size_m, 1);
  EXPECT_EQ((*source)->truth()->T_table_camera.p, truth.T_table_camera.p);
  truth.T_table_can = lifted;
  auto renderer = SceneRenderer::Create(d.tracking, d.scene.look, TableTop(d.world));
  ASSERT_TRUE(renderer) << renderer.error().message();
  EXPECT_TRUE(f.image.pixels == renderer->Render(truth, 1 * 7919u + d.scene.seed).pixels);
}

TEST(FrameSource, ImageFolderInNameOrderThenEnd) {
  DefaultData d = LoadDefaultData();
  auto synthetic = OpenSyntheticSource(d.tracking, d.scene, TableTop(d.world), 0);
  const auto dir = TempDir("images");
  std::vector<GrayImage> written;
  Frame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE((*synthetic)->Next(f));
    written.push_back(f.image);
    cv::imwrite((dir / fmt::format("frame_{:03}.png", i)).string(), AsMat(f.image));
  }
  // Stamped at tracking.toml's [image_folder] fps, 30: a folder carries no time.
  auto source = OpenFileSource(dir, d.tracking.camera, d.tracking.image_folder_fps);
  ASSERT_TRUE(source) << source.error().message();
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.stamp_ns, std::llround(i * 1e9 / 30.0));
    EXPECT_EQ(f.image.pixels, written[i].pixels) << "frame " << i;  // PNG is lossless
  }
  EXPECT_EQ(*(*source)->Next(f), SourceStatus::kEnd);
  std::filesystem::remove_all(dir);
}

TEST(FrameSource, VideoFileFramesWithTheirTimestamps) {
  DefaultData d = LoadDefaultData();
  auto synthetic = OpenSyntheticSource(d.tracking, d.scene, TableTop(d.world), 0);
  const auto dir = TempDir("video");
  const auto file = dir / "clip.avi";
  {
    cv::VideoWriter writer(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                           cv::Size(1280, 720), false);
    ASSERT_TRUE(writer.isOpened());
    Frame f;
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE((*synthetic)->Next(f));
      writer.write(AsMat(f.image));
    }
  }
  auto source = OpenFileSource(file, d.tracking.camera, 30.0);
  ASSERT_TRUE(source) << source.error().message();
  Frame f;
  int frames = 0;
  while (*(*source)->Next(f) == SourceStatus::kFrame) {
    EXPECT_EQ(f.index, frames);
    EXPECT_NEAR(double(f.stamp_ns) * 1e-9, frames / 30.0, 1e-3);
    ++frames;
  }
  EXPECT_EQ(frames, 4);
  std::filesystem::remove_all(dir);
}

TEST(FrameSource, WrongSizeAndMissingFilesAreClearErrors) {
  DefaultData d = LoadDefaultData();
  const auto dir = TempDir("small");
  cv::imwrite((dir / "a.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  auto source = OpenFileSource(dir, d.tracking.camera, 30.0);
  ASSERT_TRUE(source);
  Frame f;
  auto r = (*source)->Next(f);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            (dir / "a.png").string() + ": frame is 320x240, the camera model is 1280x720");
  auto missing = OpenFileSource(dir / "nope.mp4", d.tracking.camera, 30.0);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message(), (dir / "nope.mp4").string() + ": no such file or folder");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kobito::tracking
