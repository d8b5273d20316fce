#include "kobito/calibration/site_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "kobito/config/durable_file.hpp"
#include "kobito/config/reader.hpp"
#include "kobito/config/regular_file.hpp"
#include "kobito/config/toml_edit.hpp"

namespace kobito::calibration {
namespace {

using namespace std::chrono;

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
  auto def = LoadSiteCalibrationDef(file);
  if (!def) return std::unexpected(def.error());
  SiteCalibration s;
  static_cast<SiteCalibrationDef&>(s) = std::move(*def);
  const glm::ivec2 size_px = s.image_size_px;
  const std::string& size_where = s.image_size_where;
  if (s.intrinsics) {
    s.camera = *s.intrinsics;
    s.intrinsics_source = "inline";
  } else {
    auto c = LoadIntrinsicsFile(s.intrinsics_file);
    if (!c) return std::unexpected(c.error());
    s.camera = *c;
    s.intrinsics_source = s.intrinsics_file.string();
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
    return Fail(s.date_where, fmt::format("{} is in the future (today is {}): a typo or a wrong "
                                          "clock",
                                          DateText(s.date), DateText(today)));
  if (s.max_age_days > 0 && age_days > s.max_age_days)
    s.warnings.push_back(
        fmt::format("{}: stale: calibrated {} days ago (max_age_days = {}); "
                    "check the camera and layouts and recalibrate what moved",
                    s.date_where, age_days, s.max_age_days));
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
