#include "kobito/config/site_calibration_def.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <glm/common.hpp>
#include <string_view>
#include <vector>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

using namespace std::chrono;

// The value of `Enum` whose name (`names`, in enum order) `key` holds; the first if it holds none
// (the reader has reported that).
template <class Enum, size_t N>
Enum NamedChoice(TableReader& t, std::string_view key,
                 const std::array<std::string_view, N>& names) {
  const std::string chosen = t.Choice(key, std::vector<std::string>(names.begin(), names.end()));
  const auto at = std::ranges::find(names, chosen);
  return static_cast<Enum>(at == names.end() ? 0 : at - names.begin());
}

// "YYYY-MM-DD", a real calendar date.
std::optional<sys_days> ParseDate(const std::string& text) {
  int y = 0;
  unsigned m = 0, d = 0;
  char tail = 0;
  if (text.size() != 10 || std::sscanf(text.c_str(), "%4d-%2u-%2u%c", &y, &m, &d, &tail) != 3)
    return std::nullopt;
  const year_month_day date{year(y), month(m), day(d)};
  if (!date.ok()) return std::nullopt;
  return sys_days(date);
}

}  // namespace

std::filesystem::path DefaultSiteCalibrationFile() {
  return DefaultDataDir() / "site_calibration.toml";
}

Result<SiteCalibrationDef> LoadSiteCalibrationDef(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  const std::filesystem::path dir = file.parent_path();
  TableReader root = doc->root();
  SiteCalibrationDef s;
  s.file = file;
  if (root.Integer("version", Between(1, 1000)) != 1 && root.ok())
    root.Error("version", "this build reads version 1 only");
  s.site = root.String("site");
  const std::string date_text = root.String("date");
  s.date_where = root.Where("date");
  const auto date = ParseDate(date_text);
  if (root.ok() && !date)
    root.Error("date", fmt::format("'{}' is not a date written YYYY-MM-DD", date_text));
  if (date) s.date = *date;
  s.max_age_days = root.Integer("max_age_days", Between(0, 36500));

  TableReader camera = root.Table("camera");
  s.camera_identity.card = camera.String("card");
  s.camera_identity.serial = camera.String("serial");
  s.camera_identity_where = camera.Where("card");
  const glm::dvec2 size = camera.Vec2("image_size_px");
  s.image_size_where = camera.Where("image_size_px");
  if (camera.ok() && !(size.x >= 16 && size.y >= 16 && size.x <= 16384 && size.y <= 16384 &&
                       size == glm::floor(size)))
    camera.Error("image_size_px", "expected [width, height], whole pixels in 16..16384");
  s.image_size_px = glm::ivec2(size);
  const bool inline_intrinsics = camera.Has("intrinsics");
  if (camera.Has("intrinsics_file") == inline_intrinsics && camera.ok())
    camera.Error("intrinsics_file",
                 "give the intrinsics either as a file (intrinsics_file = \"camera.yaml\") or "
                 "inline ([camera.intrinsics]), not both or neither");
  if (inline_intrinsics)
    s.intrinsics = ReadCameraModel(camera.Table("intrinsics"));
  else if (camera.Has("intrinsics_file"))
    s.intrinsics_file = dir / camera.String("intrinsics_file");

  TableReader layouts = root.Table("layouts");
  s.can_layout_file = dir / layouts.String("can");
  s.table_layout_file = dir / layouts.String("table");

  TableReader display = root.Table("display");
  DisplayCalibration& d = s.display;
  d.monitor = display.Integer("monitor", Between(0, 63));
  d.fullscreen = display.Bool("fullscreen");
  DisplayMapping& m = d.mapping;
  m.rotation_deg = display.Integer("rotation_deg", Between(0, 270));
  if (display.ok() && m.rotation_deg % 90 != 0)
    display.Error("rotation_deg", "expected 0, 90, 180 or 270");
  m.mirror = NamedChoice<DisplayMapping::Mirror>(display, "mirror", DisplayMapping::kMirrorNames);
  m.fill = NamedChoice<DisplayMapping::Fill>(display, "mapping", DisplayMapping::kFillNames);
  if (m.fill == DisplayMapping::Fill::kHomography) {
    const std::vector<double> h = display.NumberList("homography", Between(-1e6, 1e6));
    if (display.ok() && h.size() != 9)
      display.Error("homography",
                    fmt::format("expected 9 numbers (3x3, row-major), found {}", h.size()));
    if (display.ok()) {
      for (int r = 0; r < 3; ++r)  // row-major into glm's columns
        for (int c = 0; c < 3; ++c) m.screen_from_image[c][r] = h[size_t(3 * r + c)];
    }
  } else if (display.Has("homography") && display.ok()) {
    display.Error("homography", "only used with mapping = \"homography\"");
  }
  if (display.Has("latency_ms")) d.latency_ms = display.Number("latency_ms", Between(0, 10000));

  if (root.Has("actuator")) {
    TableReader actuator = root.Table("actuator");
    ActuatorCalibration a;
    a.T_table_stage.p = actuator.Vec3("p", Between(-10.0, 10.0));
    a.T_table_stage.q = actuator.Quat("q");
    s.actuator = a;
  }
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return s;
}

}  // namespace kobito
