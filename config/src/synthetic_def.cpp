#include "kobito/config/synthetic_def.hpp"

#include <glm/geometric.hpp>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

// The bounds of synthetic.toml's quantities (a camera over a table), in one place.
Range Position() { return Between(-10.0, 10.0); }                      // m, table frame
Range Length() { return Between(0.0, 10.0); }                          // m
Range Period() { return {.min = 0.0, .max = 1e5, .min_open = true}; }  // s

}  // namespace

std::filesystem::path DefaultSyntheticFile() {
  return DefaultDataDir() / "tracking" / "synthetic.toml";
}

Result<SyntheticSceneDef> LoadSyntheticSceneDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultSyntheticFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  SyntheticSceneDef d;
  d.seed = static_cast<std::uint32_t>(root.Integer("seed", Between(0, 2147483647)));
  d.motion.fps = root.Number("fps", Between(1, 1000));
  d.track_frames = root.Integer("track_frames", Between(1, 100000000));
  TableReader look = root.Table("look");
  const Range grey = Between(0, 255);
  d.look.table_grey = look.Number("table_grey", grey);
  d.look.background_grey = look.Number("background_grey", grey);
  d.look.can_grey = look.Number("can_grey", grey);
  d.look.tag_black = look.Number("tag_black", grey);
  d.look.tag_white = look.Number("tag_white", grey);
  d.look.ambient = look.Number("ambient", Between(0, 1));
  glm::dvec3 light = look.Vec3("light_dir", Between(-1e3, 1e3));
  if (look.ok() && glm::length(light) < 1e-9) look.Error("light_dir", "must not be zero");
  if (look.ok()) d.look.light_dir = glm::normalize(light);
  d.look.exposure_jitter = look.Number("exposure_jitter", Between(0, 0.9));
  d.look.blur_sigma_px = look.Vec2("blur_sigma_px", Between(0.0, 64.0));
  if (look.ok() && !(d.look.blur_sigma_px.x <= d.look.blur_sigma_px.y))
    look.Error("blur_sigma_px", "expected [min, max] with min <= max");
  d.look.noise_sigma = look.Number("noise_sigma", Between(0, 64));
  TableReader cam = root.Table("camera");
  d.motion.eye_m = cam.Vec3("eye_m", Position());
  d.motion.target_m = cam.Vec3("target_m", Position());
  d.motion.sway_m = cam.Number("sway_m", Between(0.0, 1.0));
  TableReader can = root.Table("can");
  d.motion.can_centre_m = can.Vec3("centre_m", Position());
  d.motion.can_amplitude_m = can.Vec2("amplitude_m", Length());
  d.motion.can_period_s = can.Vec2("period_s", Period());
  d.motion.yaw_period_s = can.Number("yaw_period_s", Period());
  d.motion.lift_every_s = can.Number("lift_every_s", Period());
  d.motion.lift_duration_s = can.Number("lift_duration_s", Between(0.0, Period().max));
  d.motion.lift_height_m = can.Number("lift_height_m", Length());
  d.motion.lift_tilt_deg = can.Number("lift_tilt_deg", Between(0, 90));
  if (can.ok() && d.motion.lift_duration_s > d.motion.lift_every_s)
    can.Error("lift_duration_s", "must not exceed lift_every_s");
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
