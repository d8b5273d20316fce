#include "kobito/config/camera_calibration_def.hpp"

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {

std::filesystem::path DefaultCameraCalibrationFile() {
  return DefaultDataDir() / "calibration" / "camera_calibration.toml";
}

Result<CameraCalibrationDef> LoadCameraCalibrationDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultCameraCalibrationFile(), file);
  if (!doc) return std::unexpected(doc.error());
  CameraCalibrationDef d;
  TableReader solve = doc->root().Table("solve");
  d.solve.min_views = solve.Integer("min_views", Between(3, 10000));
  d.solve.min_points = solve.Integer("min_points", Between(4, 100000));
  d.solve.outlier_ratio = solve.Number("outlier_ratio", Between(1.0, 100.0));
  d.solve.outlier_min_px = solve.Number("outlier_min_px", Between(0.0, 1000.0));
  d.solve.max_view_rms_px = solve.Number("max_view_rms_px", Between(0.01, 1000));
  d.solve.tag_outlier_ratio = solve.Number("tag_outlier_ratio", Between(1.0, 1000));
  d.solve.tag_outlier_min_px = solve.Number("tag_outlier_min_px", Between(0, 1000));
  d.solve.max_rms_px = solve.Number("max_rms_px", Between(0.01, 1000));
  d.edge_margin_px = doc->root().Table("detect").Number("edge_margin_px", Between(0, 100));

  TableReader cap = doc->root().Table("capture");
  CaptureSettings& c = d.capture;
  c.grid_cols = cap.Integer("grid_cols", Between(1, 12));
  c.grid_rows = cap.Integer("grid_rows", Between(1, 12));
  c.points_per_region = cap.Integer("points_per_region", Between(1, 100000));
  c.far_below = cap.Number("far_below", {.min = 0.0, .max = 1.0, .min_open = true});
  c.near_from = cap.Number("near_from", {.min = 0.0, .max = 1.0, .min_open = true});
  if (cap.ok() && c.near_from <= c.far_below) cap.Error("near_from", "must be above far_below");
  c.frontal_deg = cap.Number("frontal_deg", Between(0, 90));
  c.tilt_deg = cap.Number("tilt_deg", Between(0, 90));
  if (cap.ok() && c.tilt_deg < c.frontal_deg)
    cap.Error("tilt_deg", "must not be below frontal_deg");
  c.min_sharpness = cap.Number("min_sharpness", Between(0.0, 1e6));
  c.still_px = cap.Number("still_px", {.min = 0.0, .max = 1000.0, .min_open = true});
  c.new_px = cap.Number("new_px", Between(0.0, 1000.0));
  c.enough_views = cap.Integer("enough_views", Between(1, 10000));
  c.flash_frames = cap.Integer("flash_frames", Between(1, 1000));
  c.min_points = d.solve.min_points;

  TableReader syn = doc->root().Table("synthetic");
  d.synthetic.camera_file = syn.Path("camera");
  d.synthetic.seed = std::uint32_t(syn.Integer("seed", Between(0, 2147483647)));
  d.synthetic.views = syn.Integer("views", Between(1, 10000));
  d.synthetic.frames_per_view = syn.Integer("frames_per_view", Between(1, 100));
  BoardLook& look = d.synthetic.look;
  look.paper_grey = syn.Number("paper_grey", Between(0, 255));
  look.ink_grey = syn.Number("ink_grey", Between(0, 255));
  look.background_grey = syn.Number("background_grey", Between(0, 255));
  look.blur_sigma_px = syn.Vec2("blur_sigma_px", Between(0.0, 64.0));
  if (syn.ok() && !(look.blur_sigma_px.x <= look.blur_sigma_px.y))
    syn.Error("blur_sigma_px", "expected [min, max] with min <= max");
  look.noise_sigma = syn.Number("noise_sigma", Between(0, 64));
  look.exposure_jitter = syn.Number("exposure_jitter", Between(0, 0.9));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
