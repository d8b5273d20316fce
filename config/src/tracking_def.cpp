#include "kobito/config/tracking_def.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <glm/trigonometric.hpp>
#include <numbers>
#include <set>

#include "kobito/config/data_dir.hpp"

namespace kobito {
namespace {

// The bounds of the tracking files' quantities (tracking.toml, the camera and layout files), in
// one place; the camera's are in tracking_def.hpp, shared with the tag track's header.
Range Pixels() { return Between(0.0, 4096.0); }                           // px
Range Ratio() { return Between(1.0, 100.0); }                             // of errors
Range Metres() { return {.min = 0.0, .max = 1.0, .min_open = true}; }     // m, near the can
Range Degrees() { return {.min = 0.0, .max = 180.0, .min_open = true}; }  // deg
Range Density() { return {.min = 0.0, .max = 1e6, .min_open = true}; }    // of a noise
Range Position() { return Between(-10.0, 10.0); }                         // m, of a tag

}  // namespace

const TagPlacement* TagLayout::Find(int id) const {
  for (const TagPlacement& t : tags)
    if (t.id == id) return &t;
  return nullptr;
}

CameraModel ReadCameraModel(TableReader t) {
  CameraModel c;
  c.width_px = t.Integer("width_px", Between(16, 16384));
  c.height_px = t.Integer("height_px", Between(16, 16384));
  const Range focal{.min = 0.0, .max = kMaxFocalPx, .min_open = true};
  c.fx_px = t.Number("fx_px", focal);
  c.fy_px = t.Number("fy_px", focal);
  c.cx_px = t.Number("cx_px", Between(0, c.width_px));
  c.cy_px = t.Number("cy_px", Between(0, c.height_px));
  std::vector<double> d = t.NumberList("distortion", Between(-kMaxDistortion, kMaxDistortion));
  if (t.ok() && d.size() != 5)
    t.Error("distortion",
            fmt::format("expected 5 numbers [k1, k2, p1, p2, k3], found {}", d.size()));
  if (t.ok()) std::copy(d.begin(), d.end(), c.distortion.begin());
  return c;
}

Result<CameraModel> LoadCameraToml(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  CameraModel c = ReadCameraModel(doc->root());
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return c;
}

Result<TagLayout> LoadTagLayout(const std::filesystem::path& file, const TagFamilies& families) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  TagLayout layout;
  layout.name = root.String("name");
  layout.family = root.String("family");
  const auto family = root.ok() ? families.find(layout.family) : families.end();
  if (root.ok() && family == families.end())
    root.Error("family", fmt::format("unknown tag family '{}'", layout.family));
  std::set<int> seen;
  for (TableReader t : root.TableArray("tag")) {
    TagPlacement tag;
    tag.id = t.Integer("id", NonNegative());
    tag.size_m = t.Number("size_m", Between(0.005, 2.0));
    tag.T_object_tag.p = t.Vec3("p", Position());
    tag.T_object_tag.q = t.Quat("q");
    if (t.ok() && family != families.end() && tag.id >= family->second)
      t.Error("id", fmt::format("{} has ids 0..{}", layout.family, family->second - 1));
    if (t.ok() && !seen.insert(tag.id).second)
      t.Error("id", fmt::format("tag {} appears twice in the layout", tag.id));
    layout.tags.push_back(tag);
  }
  if (root.ok() && layout.tags.empty()) root.Error("tag", "a layout needs at least one [[tag]]");
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return layout;
}

std::filesystem::path DefaultTrackingFile() {
  return DefaultDataDir() / "tracking" / "tracking.toml";
}

Result<TrackingDef> LoadTrackingDef(const std::filesystem::path& tracking_toml,
                                    const TagFamilies& families) {
  auto doc = LoadTomlOver(DefaultTrackingFile(), tracking_toml);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  TrackingDef def;
  def.camera_file = root.Path("camera");
  def.table_layout_file = root.Path("table_layout");
  def.can_layout_file = root.Path("can_layout");
  def.image_folder_fps =
      root.Table("image_folder").Number("fps", {.min = 0.0, .max = 1000.0, .min_open = true});

  TableReader det = root.Table("detector");
  def.detector.family = det.String("family");
  if (det.ok() && !families.contains(def.detector.family))
    det.Error("family", fmt::format("unknown tag family '{}'", def.detector.family));
  def.detector.quad_decimate = det.Number("quad_decimate", Between(1.0, 8.0));
  def.detector.roi_decimate = det.Number("roi_decimate", Between(1.0, 8.0));
  def.detector.quad_sigma = det.Number("quad_sigma", Between(0.0, 5.0));
  def.detector.refine_edges = det.Bool("refine_edges");
  def.detector.decode_sharpening = det.Number("decode_sharpening", Between(0.0, 5.0));
  def.detector.max_hamming = det.Integer("max_hamming", Between(0, 3));
  def.detector.min_decision_margin = det.Number("min_decision_margin", Between(0.0, 1e4));

  TableReader roi = root.Table("roi");
  def.roi.enabled = roi.Bool("enabled");
  def.roi.margin_px = roi.Number("margin_px", Pixels());
  def.roi.margin_sigmas = roi.Number("margin_sigmas", Between(0.0, 100.0));
  def.roi.full_frame_interval = roi.Integer("full_frame_interval", Between(1, 100000));
  def.roi.min_size_px = roi.Number("min_size_px", Between(8, 4096));

  TableReader pose = root.Table("pose");
  def.pose.ambiguity_ratio = pose.Number("ambiguity_ratio", Ratio());
  def.pose.max_err_px = pose.Number("max_err_px", {.min = 0.0, .max = 4096.0, .min_open = true});
  def.pose.max_turn_rad = glm::radians(pose.Number("max_turn_deg", Between(1, 180)));
  def.pose.resting_slack_m = pose.Number("resting_slack_m", Between(0.0, 1.0));
  def.pose.resting_err_ratio = pose.Number("resting_err_ratio", Ratio());
  def.pose.resting_err_slack_px = pose.Number("resting_err_slack_px", Pixels());
  const Range angle_rad{.min = 0.0, .max = std::numbers::pi / 2, .min_open = true};
  def.pose.same_rotation_rad = pose.Number("same_rotation_rad", angle_rad);
  def.pose.resting_tilt_rad = pose.Number("resting_tilt_rad", angle_rad);
  def.pose.try_resting_tilt_rad = pose.Number("try_resting_tilt_rad", angle_rad);
  def.pose.camera_mode = pose.Choice("camera_mode", {"static", "moving"}) == "moving"
                             ? CameraMode::kMoving
                             : CameraMode::kStatic;
  def.pose.static_refine_frames = pose.Integer("static_refine_frames", Between(1, 100000));
  def.pose.static_moved_m = pose.Number("static_moved_m", Metres());
  def.pose.static_moved_rad = glm::radians(pose.Number("static_moved_deg", Degrees()));

  TableReader prop = root.Table("prop");
  def.prop.hold_s = prop.Number("hold_s", Between(0.0, 60.0));
  def.prop.held_above_m = prop.Number("held_above_m", Metres());
  def.prop.position_noise_m = prop.Number("position_noise_m", Metres());
  def.prop.rotation_noise_rad = glm::radians(prop.Number("rotation_noise_deg", Degrees()));
  def.prop.acceleration_psd = prop.Number("acceleration_psd", Density());
  def.prop.angular_acceleration_psd = prop.Number("angular_acceleration_psd", Density());
  def.prop.innovation_gate = prop.Number("innovation_gate", Ratio());
  def.prop.start_speed_m_s =
      prop.Number("start_speed_m_s", {.min = 0.0, .max = 100.0, .min_open = true});
  def.prop.start_turn_rad_s =
      glm::radians(prop.Number("start_turn_deg_s", {.min = 0.0, .max = 1e5, .min_open = true}));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  def.effective_toml = doc->Text();
  return def;
}

}  // namespace kobito
