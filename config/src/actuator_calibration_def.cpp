#include "kobito/config/actuator_calibration_def.hpp"

#include <cmath>
#include <vector>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {

std::filesystem::path DefaultActuatorCalibrationFile() {
  return DefaultDataDir() / "calibration" / "actuator_calibration.toml";
}

Result<ActuatorCalibrationDef> LoadActuatorCalibrationDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultActuatorCalibrationFile(), file);
  if (!doc) return std::unexpected(doc.error());
  ActuatorCalibrationDef d;
  TableReader grid = doc->root().Table("grid");
  const std::vector<double> points = grid.NumberList("points", Between(2, 20));
  if (points.size() != 2 || points[0] != std::floor(points[0]) ||
      points[1] != std::floor(points[1]))
    grid.Error("points", "must be two whole numbers [x, y]");
  else
    d.grid_x = int(points[0]), d.grid_y = int(points[1]);
  d.grid_half_size_m = grid.Vec2("half_size_m", {.min = 0.0, .max = 10.0, .min_open = true});
  TableReader motion = doc->root().Table("motion");
  d.settle_s = motion.Number("settle_s", Between(0.0, 60.0));
  d.move_timeout_s = motion.Number("move_timeout_s", {.min = 0.0, .max = 600.0, .min_open = true});
  d.approach_m = motion.Number("approach_m", {.min = 0.0, .max = 0.1, .min_open = true});
  d.rest_m = motion.Number("rest_m", {.min = 0.0, .max = 0.01, .min_open = true});
  d.rest_m_s = motion.Number("rest_m_s", {.min = 0.0, .max = 0.1, .min_open = true});
  d.step_s = motion.Number("step_s", Between(0.0005, 0.1));
  d.connect_timeout_s = doc->root().Table("device").Number(
      "connect_timeout_s", {.min = 0.0, .max = 60.0, .min_open = true});
  TableReader observe = doc->root().Table("observe");
  d.frames = observe.Integer("frames", Between(1, 1000));
  d.max_missed_frames = observe.Integer("max_missed_frames", Between(0, 100000));
  TableReader fit = doc->root().Table("fit");
  d.fit.mirrored = fit.Bool("mirrored");
  d.fit.scale = fit.Bool("scale");
  d.fit.outlier_m = fit.Number("outlier_m", {.min = 0.0, .max = 1.0, .min_open = true});
  d.fit.min_points = fit.Integer("min_points", Between(3, 10000));
  d.max_rms_m = fit.Number("max_rms_m", {.min = 0.0, .max = 1.0, .min_open = true});
  d.stage_height_m = doc->root().Table("stage").Number("height_m", Between(-1, 1));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
