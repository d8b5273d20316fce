// The synthetic scene: the table top with its tags and the can (a cube with tags on its faces)
// seen through the camera model, with blur, noise and lighting variation, and the ground truth
// alongside. Tests, benchmarks and the demo get their frames here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <memory>

#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/tracking_def.hpp"

namespace kobito::tracking {

struct SceneLook {
  double table_grey = 170, background_grey = 60, can_grey = 200;
  double tag_black = 25, tag_white = 225;
  double ambient = 0.55;
  glm::dvec3 light_dir{0.3, 1.0, 0.2};  // unit, towards the light, table frame
  double exposure_jitter = 0.15;
  glm::dvec2 blur_sigma_px{0.5, 1.1};  // min, max
  double noise_sigma = 2.5;
};

// The scripted motion of the camera (the Kobito Window) and the can.
struct SceneMotion {
  double fps = 30;
  glm::dvec3 eye_m{0, 0.35, 0.6}, target_m{0, 0, 0};
  double sway_m = 0;
  glm::dvec3 can_centre_m{0, 0, 0.05};
  glm::dvec2 can_amplitude_m{0.3, 0.27}, can_period_s{23, 17};
  double yaw_period_s = 31;
  double lift_every_s = 12, lift_duration_s = 3, lift_height_m = 0.12, lift_tilt_deg = 35;
};

struct SyntheticSceneDef {
  std::uint32_t seed = 1;
  int track_frames = 0;  // frames `kobito track` takes of the scene without --frames
  SceneLook look;
  SceneMotion motion;
};

Result<SyntheticSceneDef> LoadSyntheticSceneDef(const std::filesystem::path& file);

struct SceneTruth {
  Pose T_table_camera;
  Pose T_table_can;
};

// Ground truth at frame `index` of the scripted motion (time index / fps).
SceneTruth ScriptedTruth(const SceneMotion& motion, double can_size_m, std::int64_t index);

// The camera's pose looking from `eye` at `target` (table frame), image x level with the table.
Pose LookAt(const glm::dvec3& eye, const glm::dvec3& target);

class SceneRenderer {
 public:
  // `table_size_m` is the table top's width (x) and depth (z).
  static Result<SceneRenderer> Create(const TrackingDef& tracking, const SceneLook& look,
                                      glm::dvec2 table_size_m);
  ~SceneRenderer();
  SceneRenderer(SceneRenderer&&) noexcept;
  SceneRenderer& operator=(SceneRenderer&&) noexcept;

  // The image the camera sees for `truth`; blur, exposure and noise are drawn from `noise_seed`,
  // so the same arguments give the same bytes.
  GrayImage Render(const SceneTruth& truth, std::uint64_t noise_seed) const;

 private:
  struct Impl;
  explicit SceneRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace kobito::tracking
