// The pose log's line byte for byte as it has been written (shortest exact numbers, the fields in
// shared/DESIGN.md's order), and a NaN refused with the frame and the field named.
#include "kobito/tracking/pose_log.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace kobito::tracking {
namespace {

TrackOutput Output() {
  TrackOutput out;
  out.frame = 12;
  out.stamp_ns = 1'400'000'000;
  out.camera_known = true;
  out.T_table_camera = {{0.0, 0.9, -0.6}, glm::dquat(0.5, 0.5, -0.5, 0.5)};
  out.table = ObjectPose{.T_camera_object = {}, .tags = 8, .err_px = 0.18};
  out.can = ObjectPose{.T_camera_object = {}, .tags = 3, .err_px = 0.21};
  out.T_table_can_measured = Pose{{0.1, 0.04, -0.25}, glm::dquat(-1.0, 0.0, 0.0, 0.0)};
  out.prop = {.T_table_can = {{0.1, 0.04, -0.25}, glm::dquat(1.0, 0.0, 0.0, 0.0)},
              .v_m_s = {0.125, 0.0, -0.5},
              .w_rad_s = {0.0, 1.0 / 3, 0.0},
              .tracked = true,
              .ever_seen = true};
  return out;
}

TEST(PoseLog, LineIsTheDesignsFieldsInTheirOrderWithShortestNumbers) {
  const auto line = PoseLogLine(Output(), 0.4, SceneTruth{});
  ASSERT_TRUE(line) << line.error().message();
  EXPECT_EQ(*line,
            R"({"t": 0.4, "frame": 12, "stamp_ns": 1400000000, )"
            R"("can": {"p": [0.1, 0.04, -0.25], "q": [1, 0, 0, 0], "v": [0.125, 0, -0.5], )"
            R"("w": [0, 0.3333333333333333, 0], "tracked": true, "held": false, "tags": 3, )"
            R"("err_px": 0.21, "measured": {"p": [0.1, 0.04, -0.25], "q": [1, -0, -0, -0]}}, )"
            R"("camera": {"p": [0, 0.9, -0.6], "q": [0.5, 0.5, -0.5, 0.5], "tags": 8, )"
            R"("err_px": 0.18}, "truth": {"can": {"p": [0, 0, 0], "q": [1, 0, 0, 0]}, )"
            R"("camera": {"p": [0, 0, 0], "q": [1, 0, 0, 0]}}})");
}

TEST(PoseLog, ANanInAPoseIsRefusedNamingTheFrameAndTheField) {
  TrackOutput out = Output();
  out.prop.T_table_can.q.x = std::numeric_limits<double>::quiet_NaN();
  auto line = PoseLogLine(out, 0.4, std::nullopt);
  ASSERT_FALSE(line);
  EXPECT_EQ(line.error().message(), "the pose log: frame 12: can.q[1]: not a finite number (nan)");
  out = Output();
  out.T_table_camera.p.z = -std::numeric_limits<double>::infinity();
  line = PoseLogLine(out, 0.4, std::nullopt);
  ASSERT_FALSE(line);
  EXPECT_EQ(line.error().message(),
            "the pose log: frame 12: camera.p[2]: not a finite number (-inf)");
}

}  // namespace
}  // namespace kobito::tracking
