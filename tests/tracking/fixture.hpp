// Shared set-up of the tracking tests: the default tracking data, world and synthetic scene.
#pragma once

#include <gtest/gtest.h>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

struct DefaultData {
  WorldDef world;
  TrackingConfig tracking;
  SyntheticSceneDef scene;
};

inline DefaultData LoadDefaultData() {
  const auto dir = DefaultDataDir();
  auto world = LoadWorldDef(dir / "world.toml");
  EXPECT_TRUE(world) << world.error().message();
  auto tracking = LoadTrackingConfig(dir / "tracking/tracking.toml", world->can_size_m);
  EXPECT_TRUE(tracking) << tracking.error().message();
  auto scene = LoadSyntheticSceneDef(dir / "tracking/synthetic.toml");
  EXPECT_TRUE(scene) << scene.error().message();
  return {*world, *tracking, *scene};
}

inline glm::dvec2 TableTop(const WorldDef& w) { return {w.table_size_m.x, w.table_size_m.z}; }

}  // namespace kobito::tracking

#include <random>

#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/projection.hpp"

namespace kobito::tracking {

// What a detector would report for `layout` seen at T_camera_object, without rendering: every
// tag facing the camera at less than `max_view_deg` from its normal and inside the image, corners
// with Gaussian noise of `noise_px`.
inline void AppendSyntheticDetections(const CameraModel& camera, const TagLayout& layout,
                                      const Pose& T_camera_object, double noise_px,
                                      std::mt19937& rng, std::vector<TagDetection>& out,
                                      double max_view_deg = 75.0) {
  std::normal_distribution<double> noise(0.0, noise_px);
  for (const TagPlacement& tag : layout.tags) {
    const Pose T_camera_tag = T_camera_object * tag.T_object_tag;
    const glm::dvec3 out_normal = T_camera_tag.q * glm::dvec3(0, 0, -1);
    const glm::dvec3 to_camera = -glm::normalize(T_camera_tag.p);
    if (glm::dot(out_normal, to_camera) < std::cos(glm::radians(max_view_deg))) continue;
    TagDetection det{.id = tag.id, .hamming = 0, .margin = 100.f, .corners_px = {}};
    bool inside = true;
    const auto corners = TagCornersInTag(tag.size_m);
    for (int k = 0; k < 4; ++k) {
      glm::dvec2 px = Project(camera, T_camera_tag * corners[k]);
      px += glm::dvec2(noise(rng), noise(rng));
      inside &= px.x >= 0 && px.y >= 0 && px.x < camera.width_px && px.y < camera.height_px;
      det.corners_px[k] = px;
    }
    if (inside) out.push_back(det);
  }
}

}  // namespace kobito::tracking
