// Tag-layout calibration: every tag's pose in its object's frame (the can, the table) from a short
// capture in which the object's tags are seen together in pairs or more, by bundle adjustment over
// all frames. docs/calibration.md, "Tag layouts".
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/layout_def.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

// One camera frame of a capture: what the detector found in it (any tags, of any object).
struct CaptureFrame {
  std::int64_t frame = 0;
  std::vector<tracking::TagDetection> detections;
};

// How the measured layout is placed in the object frame (the solve itself holds the reference tag
// at its nominal pose).
enum class ObjectFrame {
  // The reference tag keeps its nominal pose: the can's frame defined by the face the reference
  // tag is on (`--reference`). One misplaced reference tag offsets every other tag.
  kReferenceTag,
  // The can: every tag's corners rigidly fitted onto the nominal layout's (least squares), so
  // that one misplaced tag moves the frame by a fraction of its error (the default).
  kNominalFit,
  // The table: the tags' fitted plane is the table top (at the nominal tags' mean height, +y up)
  // and, in that plane, the tag centres are rigidly fitted onto the nominal layout's, which
  // places the origin (the table-top centre) and the axes.
  kTablePlane,
};

struct LayoutProblem {
  CameraModel camera;    // intrinsics, known
  TagLayout nominal;     // the ids and sizes to calibrate, and the starting guess's frame
  int reference_id = 0;  // held fixed in the solve (kReferenceTag: defines the frame)
  ObjectFrame frame = ObjectFrame::kReferenceTag;
  // How tracking solves poses (tracking.toml's [pose]); the solve sets its own max_err_px.
  PoseSettings pose;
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
  TagLayout layout;             // the measured layout: the nominal's name, family, order, sizes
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

// The rigid transform T (rotation, then translation) that minimises sum |T from[i] - to[i]|^2;
// with `axis`, the rotation is about that axis only. Least squares over the points in closed form
// (Kabsch; about an axis, the angle's atan2).
Pose FitRigid(std::span<const glm::dvec3> from, std::span<const glm::dvec3> to,
              std::optional<glm::dvec3> axis = {});

// The tags of `layout` (each of problem.nominal's ids must be in it) expressed in the object
// frame that problem.frame defines, as CalibrateLayout places its result: for comparing a truth
// with a measurement. Fails as the table's plane fit does.
Result<TagLayout> InObjectFrame(const LayoutProblem& problem, const TagLayout& layout);

// The can: the mean spacing, along their normal, of the measured tags on opposite faces (normals
// opposite in `nominal` and in `measured`), m; nullopt if there are no such two tags.
std::optional<double> OppositeFaceSpacing(const TagLayout& nominal, const TagLayout& measured);

// Refuses a measured layout that is not plausible for `nominal` (problem.nominal), saying what it
// probably means: for the can (`can_size_m` set) opposite faces measured apart by other than the
// cube's edge while no tag turned beyond the limit (a wrong tag size, which scales the layout: the
// message gives the size that fits); a tag moved or turned beyond the checks' limits (tags on
// other faces than the layout says, another object's layout).
Result<void> CheckMeasuredLayout(const LayoutCalibration& result, const TagLayout& nominal,
                                 std::optional<double> can_size_m, const LayoutChecks& checks);

// The layout as a TOML file that LoadTagLayout reads, each tag annotated with its report;
// `header` (one or more lines, without '#') opens the file as a comment.
std::string LayoutToml(const LayoutCalibration& result, const std::string& header);

}  // namespace kobito::calibration
