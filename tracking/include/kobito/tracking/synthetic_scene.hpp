// The synthetic scene: the table top with its tags and the can (a cube with tags on its faces)
// seen through the camera model, with blur, noise and lighting variation, and the ground truth
// alongside. Tests, benchmarks and the demo get their frames here; the scene is
// config/default/tracking/synthetic.toml (kobito/config/synthetic_def.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <memory>

#include "kobito/config/error.hpp"
#include "kobito/config/synthetic_def.hpp"
#include "kobito/config/types.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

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
  static Result<SceneRenderer> Create(const TrackingConfig& tracking, const SceneLook& look,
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
