// Shared set-up of the tracking tests: the default tracking data, world and synthetic scene.
#pragma once

#include <gtest/gtest.h>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_def.hpp"

namespace kobito::tracking {

struct DefaultData {
  WorldDef world;
  TrackingDef tracking;
  SyntheticSceneDef scene;
};

inline DefaultData LoadDefaultData() {
  const auto dir = DefaultDataDir();
  auto world = LoadWorldDef(dir / "world.toml");
  EXPECT_TRUE(world) << world.error().message();
  auto tracking = LoadTrackingDef(dir / "tracking/tracking.toml", world->can_size_m);
  EXPECT_TRUE(tracking) << tracking.error().message();
  auto scene = LoadSyntheticSceneDef(dir / "tracking/synthetic.toml");
  EXPECT_TRUE(scene) << scene.error().message();
  return {*world, *tracking, *scene};
}

inline glm::dvec2 TableTop(const WorldDef& w) { return {w.table_size_m.x, w.table_size_m.z}; }

}  // namespace kobito::tracking
