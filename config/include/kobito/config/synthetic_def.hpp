// The synthetic scene's file (config/default/tracking/synthetic.toml): how the table, the can and
// its tags look to the synthetic camera, and how the camera and the can move. Every value is the
// file's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "kobito/config/error.hpp"

namespace kobito {

struct SceneLook {
  double table_grey = 0, background_grey = 0, can_grey = 0;  // 0..255
  double tag_black = 0, tag_white = 0;
  double ambient = 0;
  glm::dvec3 light_dir{0.0};  // unit, towards the light, table frame
  double exposure_jitter = 0;
  glm::dvec2 blur_sigma_px{0.0};  // min, max
  double noise_sigma = 0;

  bool operator==(const SceneLook&) const = default;
};

// The scripted motion of the camera (the Kobito Window) and the can.
struct SceneMotion {
  double fps = 0;
  glm::dvec3 eye_m{0.0}, target_m{0.0};
  double sway_m = 0;
  glm::dvec3 can_centre_m{0.0};
  glm::dvec2 can_amplitude_m{0.0}, can_period_s{0.0};
  double yaw_period_s = 0;
  double lift_every_s = 0, lift_duration_s = 0, lift_height_m = 0, lift_tilt_deg = 0;

  bool operator==(const SceneMotion&) const = default;
};

struct SyntheticSceneDef {
  std::uint32_t seed = 0;
  int track_frames = 0;  // frames `kobito track` takes of the scene without --frames
  SceneLook look;
  SceneMotion motion;

  bool operator==(const SyntheticSceneDef&) const = default;
};

// The embedded default: tracking/synthetic.toml of DefaultDataDir().
std::filesystem::path DefaultSyntheticFile();

// Reads `file` over DefaultSyntheticFile() (a field the file leaves out is the default file's);
// errors name file:line and field (unknown fields are errors).
Result<SyntheticSceneDef> LoadSyntheticSceneDef(const std::filesystem::path& file);

}  // namespace kobito
