#include "kobito/config/layout_def.hpp"

#include <numbers>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {

std::filesystem::path DefaultLayoutCalibrationFile() {
  return DefaultDataDir() / "calibration" / "layout.toml";
}

Result<LayoutCalibrationDef> LoadLayoutCalibrationDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultLayoutCalibrationFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  LayoutCalibrationDef d;
  TableReader solver = root.Table("solver");
  d.solver.huber_px = solver.Number("huber_px", {.min = 0.0, .max = 1000.0, .min_open = true});
  d.solver.min_frames = solver.Integer("min_frames", Between(1, 100000));
  d.solver.min_views_per_tag = solver.Integer("min_views_per_tag", Between(1, 100000));
  d.solver.max_view_err_px =
      solver.Number("max_view_err_px", {.min = 0.0, .max = 1000.0, .min_open = true});
  d.solver.warn_tag_rms_px =
      solver.Number("warn_tag_rms_px", {.min = 0.0, .max = 1000.0, .min_open = true});
  d.solver.consensus_rad =
      solver.Number("consensus_rad", {.min = 0.0, .max = std::numbers::pi / 2, .min_open = true});
  TableReader synthetic = root.Table("synthetic");
  d.synthetic.frames = synthetic.Integer("frames", Between(1, 10000));
  d.synthetic.can_distance_m = synthetic.Number("can_distance_m", Between(0.1, 3.0));
  d.synthetic.table_height_m = synthetic.Number("table_height_m", Between(0.1, 3.0));
  TableReader checks = root.Table("checks");
  d.checks.max_change_mm = checks.Number("max_change_mm", Between(0.01, 1000));
  d.checks.max_change_deg = checks.Number("max_change_deg", Between(0.01, 180));
  d.checks.max_edge_error = checks.Number("max_edge_error_percent", Between(0.01, 50)) / 100;
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
