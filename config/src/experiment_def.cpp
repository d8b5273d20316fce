#include "kobito/config/experiment_def.hpp"

#include <fmt/format.h>

#include <cmath>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

std::vector<int> Indices(TableReader& t, std::string_view key, size_t size) {
  std::vector<int> out;
  for (double v : t.NumberList(key, Between(0.0, double(size) - 1.0))) {
    if (v != std::floor(v)) t.Error(key, fmt::format("{} is not an index", v));
    out.push_back(int(v));
  }
  return out;
}

}  // namespace

std::filesystem::path DefaultExperimentFile() { return DefaultDataDir() / "experiment.toml"; }

Result<ExperimentDef> LoadExperimentDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultExperimentFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  ExperimentDef d;
  d.settle_s = root.Table("subject").Number("settle_s", Between(0.0, 60.0));
  TableReader grid = root.Table("grid");
  d.heights = grid.NumberList("heights", Between(0.0, 1.0));
  d.lateral = grid.NumberList("lateral", Between(-1.0, 1.0));
  d.directions_deg = grid.NumberList("directions_deg", Between(-360.0, 360.0));
  const Range impulse{.min = 0.0, .max = 1.0, .min_open = true};
  d.weak_n_s = grid.Number("weak_n_s", impulse);
  d.strong_n_s = grid.Number("strong_n_s", impulse);
  d.duration_s = grid.Number("duration_s", Between(0.0, 1.0));
  if (grid.ok() && !(d.weak_n_s < d.strong_n_s)) grid.Error("strong_n_s", "must be above weak_n_s");
  for (auto* list : {&d.heights, &d.lateral, &d.directions_deg})
    if (grid.ok() && list->empty()) grid.Error({}, "every grid list needs at least one value");
  TableReader dbl = root.Table("double");
  d.intervals_s = dbl.NumberList("intervals_s", {.min = 0.0, .max = 60.0, .min_open = true});
  d.second_directions_deg = dbl.NumberList("second_directions_deg", Between(-360.0, 360.0));
  for (const std::string& s : dbl.StringList("second_strengths")) {
    if (s != "weak" && s != "strong")
      dbl.Error("second_strengths", fmt::format("'{}' is neither weak nor strong", s));
    d.second_strong.push_back(s == "strong");
  }
  TableReader rest = root.Table("rest");
  d.rest_speed_m_s = rest.Number("speed_m_s", {.min = 0.0, .max = 10.0, .min_open = true});
  d.rest_rate_rad_s = rest.Number("rate_rad_s", {.min = 0.0, .max = 100.0, .min_open = true});
  d.rest_for_s = rest.Number("for_s", Between(0.0, 60.0));
  d.timeout_s = rest.Number("timeout_s", {.min = 0.0, .max = 600.0, .min_open = true});
  TableReader cls = root.Table("classifier");
  d.lying_deg = cls.Number("lying_deg", Between(1.0, 89.0));
  d.travel_min_m = cls.Number("travel_min_m", {.min = 0.0, .max = 10.0, .min_open = true});
  d.turn_min_deg = cls.Number("turn_min_deg", Between(0.0, 180.0));
  TableReader obs = root.Table("observer");
  d.observed_heights = Indices(obs, "heights", d.heights.size());
  d.observed_lateral = Indices(obs, "lateral", d.lateral.size());
  d.observed_directions = Indices(obs, "directions", d.directions_deg.size());
  TableReader sheet = root.Table("sheet");
  ExperimentDef::Sheet& s = d.sheet;
  s.frame_every_s = sheet.Number("frame_every_s", {.min = 0.0, .max = 10.0, .min_open = true});
  s.max_frames = sheet.Integer("max_frames", Between(1, 1000));
  s.columns = sheet.Integer("columns", Between(1, 100));
  const std::vector<double> thumb = sheet.NumberList("thumb_px", Between(16.0, 2048.0));
  if (sheet.ok() && thumb.size() != 2) sheet.Error("thumb_px", "needs [width, height]");
  if (thumb.size() == 2) s.thumb_px = {int(thumb[0]), int(thumb[1])};
  s.camera_m = sheet.Vec3("camera_from_table_m", Between(-10.0, 10.0));
  s.looks_at_m = sheet.Vec3("camera_looks_at_m", Between(-10.0, 10.0));
  s.fov_deg = sheet.Number("fov_deg", Between(5.0, 150.0));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
