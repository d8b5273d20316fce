// The site calibration: one file per installation that says which camera was calibrated, its
// intrinsics, the measured tag layouts, the display and the actuator, and when. `kobito run`
// reads it. Its schema: kobito/config/site_calibration_def.hpp (docs/calibration.md, "The site
// calibration file"); here the files it names are read and it is held to the camera in use.
#pragma once

#include <array>
#include <chrono>
#include <filesystem>
#include <glm/vec2.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/site_calibration_def.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

// A site file's fields (SiteCalibrationDef) and what they name, read: the intrinsics and the
// layouts.
struct SiteCalibration : SiteCalibrationDef {
  std::string intrinsics_source;  // the file the intrinsics were read from, or "inline"
  CameraModel camera;             // its size is the file's image_size_px
  TagLayout can, table;
  // Problems that leave the calibration usable: stale, no camera identity recorded.
  std::vector<std::string> warnings;
};

// What the caller knows about the installation it runs: each check is made when its value is set.
struct SiteExpectations {
  std::optional<glm::ivec2> camera_size_px;    // the size the live camera delivers
  std::optional<CameraIdentity> camera;        // the live camera's identity
  std::optional<std::chrono::sys_days> today;  // for the age; unset: the system clock's date
};

// Reads the file (LoadSiteCalibrationDef) and the intrinsics and layout files it names (relative
// to it), and validates them. Errors name file:line: field: missing or malformed fields, an
// intrinsics size other than image_size_px, a live camera of another size or identity (its
// intrinsics do not apply), a date in the future.
Result<SiteCalibration> LoadSiteCalibration(const std::filesystem::path& file,
                                            const SiteExpectations& expect);

// Whether the live camera is the one calibrated: another card name, or another serial where both
// are known, is an error naming both identities and the file:line of [camera] card. A file that
// records no identity passes (LoadSiteCalibration warned about it).
Result<void> CheckCameraIdentity(const SiteCalibration& site, const CameraIdentity& live);

// The site's camera model and layouts replace those of `def` (left unchanged on failure: a layout
// of another family than the detector's, a tag id in both layouts).
Result<void> ApplyTo(const SiteCalibration& site, tracking::TrackingConfig& def);

// Writes `section` (its `[name]` header first) into the TOML file `file`: an existing file is
// parsed and only its [name] table is replaced (ReplaceTomlTable, kobito/config/toml_edit.hpp:
// every other key, comment and line end kept, the section where the old table was); a missing
// one gets just the section. Written through a PartialFile
// (kobito/config/durable_file.hpp). Each calibration command saves its own table through this. A
// file that is not valid TOML is an error naming its line and column, and is left as it was.
Result<void> SaveSiteSection(const std::filesystem::path& file, std::string_view name,
                             std::string_view section);
// Whether the TOML file `file` defines a [name] table (false when there is no file); a file that
// cannot be read or parsed is an error naming it.
Result<bool> HasSiteSection(const std::filesystem::path& file, std::string_view name);

}  // namespace kobito::calibration
