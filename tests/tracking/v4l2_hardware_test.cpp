// A real camera (label `hardware`, never in CI): $KOBITO_CAMERA or /dev/video0 at the default
// camera model's size gives frames with rising stamps, and names itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "fixture.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::tracking {
namespace {

TEST(V4l2Hardware, RealCameraDeliversFramesWithRisingStamps) {
  DefaultData d = LoadDefaultData();
  const char* env = std::getenv("KOBITO_CAMERA");
  auto source =
      OpenV4l2Source(env ? env : "/dev/video0", d.tracking.camera, {}, SystemV4l2Device());
  ASSERT_TRUE(source) << source.error().message();
  Frame f;
  std::vector<StampNs> stamps;
  for (int tries = 0; stamps.size() < 10 && tries < 200; ++tries) {
    auto s = (*source)->Next(f);
    ASSERT_TRUE(s) << s.error().message();
    if (*s == SourceStatus::kFrame) stamps.push_back(f.stamp_ns);
  }
  ASSERT_EQ(stamps.size(), 10u);
  EXPECT_TRUE(std::ranges::is_sorted(stamps));
  EXPECT_EQ(f.image.width, d.tracking.camera.width_px);
}

TEST(V4l2Hardware, RealCameraHasACardName) {
  const char* env = std::getenv("KOBITO_CAMERA");
  auto id = QueryV4l2Identity(env ? env : "/dev/video0", *SystemV4l2Device());
  ASSERT_TRUE(id) << id.error().message();
  EXPECT_FALSE(id->card.empty());
  std::printf("card '%s', serial '%s'\n", id->card.c_str(), id->serial.c_str());
}

}  // namespace
}  // namespace kobito::tracking
