#include "kobito/tracking/tracking_config.hpp"

#include <fmt/format.h>

#include "camera_yaml.hpp"
#include "kobito/tracking/detector.hpp"

namespace kobito::tracking {

std::array<glm::dvec3, 4> TagCornersInTag(double size_m) {
  const double h = size_m / 2;
  return {glm::dvec3{-h, h, 0}, glm::dvec3{h, h, 0}, glm::dvec3{h, -h, 0}, glm::dvec3{-h, -h, 0}};
}

Result<CameraModel> LoadCameraModel(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".yaml" || ext == ".yml") return LoadCameraModelYaml(file);
  return LoadCameraToml(file);
}

Result<TagLayout> LoadTagLayout(const std::filesystem::path& file) {
  return kobito::LoadTagLayout(file, KnownTagFamilies());
}

Result<void> CheckLayouts(const TrackingConfig& def, const std::string& where) {
  for (const TagLayout* l : {&def.table, &def.can}) {
    if (l->tags.empty()) return Fail(where, fmt::format("layout '{}' has no tags", l->name));
    if (l->family != def.detector.family)
      return Fail(where, fmt::format("layout '{}' uses {} but the detector looks for {}", l->name,
                                     l->family, def.detector.family));
  }
  for (const TagPlacement& t : def.can.tags)
    if (def.table.Find(t.id))
      return Fail(where, fmt::format("tag {} is in both the table and the can layout", t.id));
  return {};
}

// tracking.toml's `file` as read, and the config it and the files it names make.
static Result<TrackingConfig> Read(const TrackingDef& file, const std::filesystem::path& where,
                                   double can_size_m) {
  TrackingConfig def{.camera = {},
                     .table = {},
                     .can = {},
                     .can_size_m = can_size_m,
                     .image_folder_fps = file.image_folder_fps,
                     .detector = file.detector,
                     .roi = file.roi,
                     .pose = file.pose,
                     .prop = file.prop};
  auto camera = LoadCameraModel(file.camera_file);
  if (!camera) return std::unexpected(camera.error());
  def.camera = *camera;
  auto table = LoadTagLayout(file.table_layout_file);
  if (!table) return std::unexpected(table.error());
  def.table = std::move(*table);
  auto can = LoadTagLayout(file.can_layout_file);
  if (!can) return std::unexpected(can.error());
  def.can = std::move(*can);
  if (auto checked = CheckLayouts(def, where.string()); !checked)
    return std::unexpected(checked.error());
  return def;
}

Result<TrackingConfig> LoadTrackingConfig(const std::filesystem::path& tracking_toml,
                                          double can_size_m) {
  auto file = LoadTrackingDef(tracking_toml, KnownTagFamilies());
  if (!file) return std::unexpected(file.error());
  return Read(*file, tracking_toml, can_size_m);
}

Result<std::string> EffectiveTrackingConfig(const std::filesystem::path& tracking_toml,
                                            double can_size_m) {
  auto file = LoadTrackingDef(tracking_toml, KnownTagFamilies());
  if (!file) return std::unexpected(file.error());
  if (auto def = Read(*file, tracking_toml, can_size_m); !def) return std::unexpected(def.error());
  return file->effective_toml;
}

}  // namespace kobito::tracking
