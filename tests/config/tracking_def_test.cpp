// The tracking files as config/ reads them: tracking.toml over its default, the camera and the
// tag layouts read whole. (tests/tracking/tracking_config_test.cpp: what tracking builds of them.)
#include "kobito/config/tracking_def.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <tuple>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

// Two families, as a detector would name them.
const TagFamilies kFamilies = {{"tag36h11", 587}, {"tag16h5", 30}};

Result<TrackingDef> Load(const std::filesystem::path& file) {
  return LoadTrackingDef(file, kFamilies);
}

TEST(TrackingDef, DefaultLoads) {
  auto def = Load(DefaultTrackingFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->camera_file, DefaultDataDir() / "tracking" / "camera.toml");
  EXPECT_EQ(def->table_layout_file, DefaultDataDir() / "tracking" / "table_tags.toml");
  EXPECT_EQ(def->detector.family, "tag36h11");
  EXPECT_EQ(def->detector.max_hamming, 1);
  EXPECT_EQ(def->roi.full_frame_interval, 30);
  EXPECT_EQ(def->pose.camera_mode, CameraMode::kStatic);
}

TEST(TrackingDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  // The files it names resolve against the folder of the file naming them: compared apart.
  test_support::ExpectEveryKeyFallsBackToTheDefault(
      DefaultTrackingFile(), Load,
      [](const TrackingDef& d) { return std::tie(d.detector, d.roi, d.pose, d.prop); });
}

TEST(TrackingDef, AFamilyTheDetectorLacksNamesFileLineAndField) {
  auto def = Load(test_support::EditedDefault("tracking/tracking.toml", R"(family = "tag36h11")",
                                              R"(family = "tag25h9")"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(std::regex_search(def.error().message(),
                                std::regex(R"(tracking\.toml:\d+: detector\.family: unknown tag )"
                                           R"(family 'tag25h9')")))
      << def.error().message();
}

TEST(TrackingDef, ALayoutIdBeyondItsFamilyNamesFileLineAndField) {
  const auto file =
      test_support::EditedDefault("tracking/can_tags.toml", R"(id = 4\b)", "id = 600");
  auto layout = LoadTagLayout(file, kFamilies);
  ASSERT_FALSE(layout);
  EXPECT_TRUE(std::regex_search(layout.error().message(),
                                std::regex(R"(can_tags\.toml:\d+: tag\[4\]\.id: tag36h11 has ids )"
                                           R"(0\.\.586)")))
      << layout.error().message();
}

TEST(TrackingDef, ACameraFileIsReadWhole) {
  auto camera = LoadCameraToml(DefaultDataDir() / "tracking" / "camera.toml");
  ASSERT_TRUE(camera) << camera.error().message();
  EXPECT_EQ(camera->width_px, 1280);
  auto partial = LoadCameraToml(
      test_support::EditedDefault("tracking/camera.toml", R"(fx_px = [^\n]*\n)", ""));
  ASSERT_FALSE(partial);
  EXPECT_NE(partial.error().message().find("missing field 'fx_px'"), std::string::npos)
      << partial.error().message();
}

}  // namespace
}  // namespace kobito
