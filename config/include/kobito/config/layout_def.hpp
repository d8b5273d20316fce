// The settings of tag-layout calibration (config/default/calibration/layout.toml,
// docs/calibration.md, "Tag layouts"): the bundle adjustment, the scripted capture of `--source
// synthetic`, the checks a measured layout is held to. A settings file: read over its embedded
// default. The calibration module solves with them (kobito/calibration/layout_calibration.hpp).
#pragma once

#include <filesystem>

#include "kobito/config/error.hpp"

namespace kobito {

struct LayoutSolverSettings {
  double huber_px = 0;        // corner residuals beyond this weigh linearly, not squared
  int min_frames = 0;         // frames showing two or more of the object's tags
  int min_views_per_tag = 0;  // frames in which a tag is seen with another of the object's
  // One tag in one frame whose RMS corner error exceeds this, fitted alone at the start or within
  // the layout after a first solve, is left out (a misdetection, a tag peeling off).
  double max_view_err_px = 0;
  double warn_tag_rms_px = 0;  // a tag whose RMS residual exceeds this is flagged as suspect
  double consensus_rad = 0;    // two tags' per-frame relative rotations within this agree

  bool operator==(const LayoutSolverSettings&) const = default;
};

// The scripted capture of `--source synthetic` (kobito/calibration/synthetic_capture.hpp).
struct SyntheticCaptureDef {
  int frames = 0;
  double can_distance_m = 0;  // from the camera to the can held up in front of it
  double table_height_m = 0;  // of the camera above the table top

  bool operator==(const SyntheticCaptureDef&) const = default;
};

// What a measured layout is held to before it is written (CheckMeasuredLayout).
struct LayoutChecks {
  // A tag further than this from its nominal pose was not re-stuck by hand: the layout is not
  // this object's (tags on other faces, a forgotten --config).
  double max_change_mm = 0;
  double max_change_deg = 0;
  // The can: tags on opposite faces measured further apart or closer than the cube's edge by more
  // than this fraction mean a wrong tag size in the layout (the file: max_edge_error_percent).
  double max_edge_error = 0;

  bool operator==(const LayoutChecks&) const = default;
};

struct LayoutCalibrationDef {
  LayoutSolverSettings solver;
  SyntheticCaptureDef synthetic;
  LayoutChecks checks;

  bool operator==(const LayoutCalibrationDef&) const = default;
};

// The embedded default: calibration/layout.toml of DefaultDataDir().
std::filesystem::path DefaultLayoutCalibrationFile();

// Reads `file` over DefaultLayoutCalibrationFile() (a field the file leaves out is the default
// file's); errors name file:line: field.
Result<LayoutCalibrationDef> LoadLayoutCalibrationDef(const std::filesystem::path& file);

}  // namespace kobito
