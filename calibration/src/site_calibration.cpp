#include "kobito/calibration/site_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "kobito/config/durable_file.hpp"
#include "kobito/config/reader.hpp"
#include "kobito/config/regular_file.hpp"
#include "kobito/config/toml_edit.hpp"

namespace kobito::calibration {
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

std::string DateText(sys_days days) {
  const year_month_day d(days);
  return fmt::format("{:04}-{:02}-{:02}", int(d.year()), unsigned(d.month()), unsigned(d.day()));
}

std::string SizeText(int w, int h) { return fmt::format("{}x{}", w, h); }

std::string IdentityText(const CameraIdentity& c) {
  return c.serial.empty() ? fmt::format("'{}'", c.card)
                          : fmt::format("'{}' (serial {})", c.card, c.serial);
}

Result<CameraModel> LoadIntrinsicsFile(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".toml" || ext == ".yaml" || ext == ".yml") return tracking::LoadCameraModel(path);
  return Fail(path.string(),
              "unknown intrinsics format: expected OpenCV FileStorage YAML (.yaml, .yml, as "
              "kobito calibrate camera writes it) or a tracking camera file (.toml)");
}

}  // namespace

Result<SiteCalibration> LoadSiteCalibration(const std::filesystem::path& file,
                                            const SiteExpectations& expect) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  const std::filesystem::path dir = file.parent_path();
  TableReader root = doc->root();
  SiteCalibration s;
  s.file = file;
  if (root.Integer("version", Between(1, 1000)) != 1 && root.ok())
    root.Error("version", "this build reads version 1 only");
  s.site = root.String("site");
  const std::string date_text = root.String("date");
  const std::string date_where = root.Where("date");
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
  const std::string size_where = camera.Where("image_size_px");
  if (camera.ok() && !(size.x >= 16 && size.y >= 16 && size.x <= 16384 && size.y <= 16384 &&
                       size == glm::floor(size)))
    camera.Error("image_size_px", "expected [width, height], whole pixels in 16..16384");
  const glm::ivec2 size_px(size);
  std::optional<std::filesystem::path> intrinsics_file;
  const bool inline_intrinsics = camera.Has("intrinsics");
  if (camera.Has("intrinsics_file") == inline_intrinsics && camera.ok())
    camera.Error("intrinsics_file",
                 "give the intrinsics either as a file (intrinsics_file = \"camera.yaml\") or "
                 "inline ([camera.intrinsics]), not both or neither");
  if (inline_intrinsics) {
    s.camera = ReadCameraModel(camera.Table("intrinsics"));
    s.intrinsics_source = "inline";
  } else if (camera.Has("intrinsics_file")) {
    intrinsics_file = dir / camera.String("intrinsics_file");
    s.intrinsics_source = intrinsics_file->string();
  }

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

  if (intrinsics_file) {
    auto c = LoadIntrinsicsFile(*intrinsics_file);
    if (!c) return std::unexpected(c.error());
    s.camera = *c;
  }
  if (s.camera.width_px != size_px.x || s.camera.height_px != size_px.y)
    return Fail(size_where,
                fmt::format("{} but the intrinsics ({}) are for {}: they must be from a "
                            "calibration at the size the camera runs at",
                            SizeText(size_px.x, size_px.y), s.intrinsics_source,
                            SizeText(s.camera.width_px, s.camera.height_px)));
  for (auto [layout, path] :
       {std::pair{&s.can, &s.can_layout_file}, {&s.table, &s.table_layout_file}}) {
    auto loaded = tracking::LoadTagLayout(*path);
    if (!loaded) return std::unexpected(loaded.error());
    *layout = std::move(*loaded);
  }

  // The camera in use and the age.
  if (expect.camera_size_px && *expect.camera_size_px != size_px)
    return Fail(size_where,
                fmt::format("calibrated at {} but the camera in use delivers {}: set the camera "
                            "to {}, or calibrate it at {} (kobito calibrate camera)",
                            SizeText(size_px.x, size_px.y),
                            SizeText(expect.camera_size_px->x, expect.camera_size_px->y),
                            SizeText(size_px.x, size_px.y),
                            SizeText(expect.camera_size_px->x, expect.camera_size_px->y)));
  if (s.camera_identity.card.empty())
    s.warnings.push_back(
        fmt::format("{}: no camera identity recorded: cannot tell whether this "
                    "calibration is of the camera in use",
                    s.camera_identity_where));
  if (expect.camera) {
    if (auto same = CheckCameraIdentity(s, *expect.camera); !same)
      return std::unexpected(same.error());
  }
  const sys_days today = expect.today ? *expect.today : floor<days>(system_clock::now());
  const int age_days = int((today - s.date).count());
  if (age_days < 0)
    return Fail(date_where, fmt::format("{} is in the future (today is {}): a typo or a wrong "
                                        "clock",
                                        date_text, DateText(today)));
  if (s.max_age_days > 0 && age_days > s.max_age_days)
    s.warnings.push_back(
        fmt::format("{}: stale: calibrated {} days ago (max_age_days = {}); "
                    "check the camera and layouts and recalibrate what moved",
                    date_where, age_days, s.max_age_days));
  return s;
}

Result<void> CheckCameraIdentity(const SiteCalibration& site, const CameraIdentity& live) {
  const CameraIdentity& calibrated = site.camera_identity;
  if (calibrated.card.empty()) return {};
  const bool other_card = live.card != calibrated.card;
  const bool other_serial =
      !calibrated.serial.empty() && !live.serial.empty() && live.serial != calibrated.serial;
  if (other_card || other_serial)
    return Fail(site.camera_identity_where,
                fmt::format("calibrated with camera {} but the camera in use is {}: the "
                            "intrinsics do not apply; calibrate this camera (kobito calibrate "
                            "camera) and update the file",
                            IdentityText(calibrated), IdentityText(live)));
  return {};
}

Result<void> ApplyTo(const SiteCalibration& site, tracking::TrackingConfig& def) {
  tracking::TrackingConfig applied = def;
  applied.camera = site.camera;
  applied.can = site.can;
  applied.table = site.table;
  if (auto ok = tracking::CheckLayouts(applied, site.file.string()); !ok) return ok;
  def = std::move(applied);
  return {};
}

Result<bool> HasSiteSection(const std::filesystem::path& file, std::string_view name) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return false;
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  return doc->root().Has(name);
}

Result<void> SaveSiteSection(const std::filesystem::path& file, std::string_view name,
                             std::string_view section) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return WriteFileAtomically(file, section, "the site file");
  auto text = ReadRegularFile(file, kMaxTomlBytes);
  if (!text) return std::unexpected(text.error());
  auto replaced = ReplaceTomlTable(*text, file, name, section);
  if (!replaced) return std::unexpected(replaced.error());
  return WriteFileAtomically(file, *replaced, "the site file");
}

}  // namespace kobito::calibration
