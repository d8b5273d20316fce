// Loading the tracking data: the defaults load clean; mistakes name file, line and field.
#include "kobito/tracking/tracking_def.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "kobito/config/data_dir.hpp"

namespace kobito::tracking {
namespace {

// A copy of config/default/tracking with `file` replaced by `text`.
std::filesystem::path CopyWith(const std::string& file, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kobito_tracking_def_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::copy(DefaultDataDir() / "tracking", dir);
  std::ofstream(dir / file, std::ios::trunc) << text;
  return dir;
}

TEST(TrackingDef, DefaultsLoad) {
  auto def = LoadTrackingDef(DefaultDataDir() / "tracking/tracking.toml", 0.08);
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->camera.width_px, 1280);
  EXPECT_EQ(def->table.tags.size(), 8u);
  EXPECT_EQ(def->can.tags.size(), 5u);
  EXPECT_EQ(def->detector.family, "tag36h11");
}

TEST(TrackingDef, DuplicateTagIdNamesFileLineAndField) {
  const auto dir = CopyWith("can_tags.toml", R"(name = "can"
family = "tag36h11"
[[tag]]
id = 0
size_m = 0.06
p = [0.0, 0.04, 0.0]
q = [1.0, 0.0, 0.0, 0.0]
[[tag]]
id = 0
size_m = 0.06
p = [0.0, 0.0, 0.04]
q = [1.0, 0.0, 0.0, 0.0]
)");
  auto def = LoadTrackingDef(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_EQ(def.error().message(),
            (dir / "can_tags.toml").string() + ":9: tag[1].id: tag 0 appears twice in the layout");
  std::filesystem::remove_all(dir);
}

TEST(TrackingDef, IdOutsideTheFamilyAndShortDistortionAreErrors) {
  auto dir = CopyWith("camera.toml", R"(width_px = 1280
height_px = 720
fx_px = 900.0
fy_px = 900.0
cx_px = 640.0
cy_px = 360.0
distortion = [0.1, 0.0, 0.0, 0.0]
)");
  auto def = LoadTrackingDef(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_EQ(def.error().message(),
            (dir / "camera.toml").string() +
                ":7: distortion: expected 5 numbers [k1, k2, p1, p2, k3], found 4");
  dir = CopyWith("table_tags.toml", R"(name = "table"
family = "tag36h11"
[[tag]]
id = 600
size_m = 0.06
p = [0.0, 0.0, 0.0]
q = [1.0, 0.0, 0.0, 0.0]
)");
  def = LoadTrackingDef(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_EQ(def.error().message(),
            (dir / "table_tags.toml").string() + ":4: tag[0].id: tag36h11 has ids 0..586");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kobito::tracking
