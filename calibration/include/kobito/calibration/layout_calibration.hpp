// Tag-layout calibration: every tag's pose in its object's frame (the can, the table) from a short
// capture in which the object's tags are seen together in pairs or more, by bundle adjustment over
// all frames. docs/calibration.md, "Tag layouts".
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tracking_def.hpp"

namespace kobito::calibration {

// One camera frame of a capture: what the detector found in it (any tags, of any object).
struct CaptureFrame {
  std::int64_t frame = 0;
  std::vector<tracking::TagDetection> detections;
};

struct LayoutSolverSettings {
  double huber_px = 1.0;      // corner residuals beyond this weigh linearly, not squared
  int min_frames = 5;         // frames showing two or more of the object's tags
  int min_views_per_tag = 3;  // frames in which a tag is seen with another of the object's
  // One tag in one frame whose RMS corner error exceeds this, fitted alone at the start or within
  // the layout after a first solve, is left out (a misdetection, a tag peeling off).
  double max_view_err_px = 3;
  double warn_tag_rms_px = 1.0;  // a tag whose RMS residual exceeds this is flagged as suspect
};

// The scripted capture of `--source synthetic` (synthetic_capture.hpp).
struct SyntheticCaptureDef {
  int frames = 24;
  double can_distance_m = 0.35;  // from the camera to the can held up in front of it
  double table_height_m = 0.55;  // of the camera above the table top
};

// config/default/calibration/layout.toml.
struct LayoutCalibrationDef {
  LayoutSolverSettings solver;
  SyntheticCaptureDef synthetic;
};

Result<LayoutCalibrationDef> LoadLayoutCalibrationDef(const std::filesystem::path& file);

// How the measured layout is placed in the object frame (the solve itself holds the reference tag
// at its nominal pose).
enum class ObjectFrame {
  // The reference tag keeps its nominal pose: the can, whose frame is the cube's, defined by the
  // face the reference tag is on.
  kReferenceTag,
  // The table: the tags' fitted plane is the table top (at the nominal tags' mean height, +y up)
  // and, in that plane, the tag centres are rigidly fitted onto the nominal layout's, which
  // places the origin (the table-top centre) and the axes.
  kTablePlane,
};

struct LayoutProblem {
  tracking::CameraModel camera;  // intrinsics, known
  tracking::TagLayout nominal;   // the ids and sizes to calibrate, and the starting guess's frame
  int reference_id = 0;          // must be in `nominal`
  ObjectFrame frame = ObjectFrame::kReferenceTag;
};

struct TagReport {
  int id = 0;
  int views = 0;            // frames the tag was used in
  double rms_px = 0;        // RMS corner reprojection residual after the solve
  double max_px = 0;        // largest corner residual
  double moved_mm = 0;      // position change from the nominal layout
  double turned_deg = 0;    // rotation change from the nominal layout
  double off_plane_mm = 0;  // kTablePlane: the tag centre's distance from the fitted plane
  bool suspect = false;     // rms_px above the settings' warn_tag_rms_px
};

struct LayoutCalibration {
  tracking::TagLayout layout;   // the measured layout: the nominal's name, family, order, sizes
  std::vector<TagReport> tags;  // in layout order
  int frames_used = 0;          // frames that entered the solve
  int frames_total = 0;         // frames in the capture
  double rms_px = 0;            // over all corners used
};

// Fails, naming tag ids and saying what to capture next, when the capture cannot determine every
// tag of `problem.nominal` (a tag never seen, or never together with the reference tag's group of
// co-visible tags, too few frames or views) or when the solve does not converge.
Result<LayoutCalibration> CalibrateLayout(const LayoutProblem& problem,
                                          std::span<const CaptureFrame> capture,
                                          const LayoutSolverSettings& settings);

// The layout as a TOML file that tracking::LoadTagLayout reads, each tag annotated with its report;
// `header` (one or more lines, without '#') opens the file as a comment.
std::string LayoutToml(const LayoutCalibration& result, const std::string& header);

}  // namespace kobito::calibration
