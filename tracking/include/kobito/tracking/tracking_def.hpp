// The tracking configuration (config/default/tracking/): camera model, tag layouts of the table
// and the can, detector, ROI, pose and prop-state settings. Loaded from TOML with errors that
// name file, line and field.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/reader.hpp"
#include "kobito/config/types.hpp"

namespace kobito::tracking {

// OpenCV's pinhole camera with plumb-bob distortion. Pixel (0, 0) is the centre of the top-left
// pixel; the camera frame is x right, y down, z forward.
struct CameraModel {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  std::array<double, 5> distortion{};  // k1, k2, p1, p2, k3
};

// What every camera file (camera.toml, an OpenCV camera.yaml) is held to: focal lengths in
// (0, kMaxFocalPx] (kMaxFocalPx is a field of view of about 1 degree at 2000 px), the principal
// point in the image (0..width_px, 0..height_px) and distortion coefficients within
// +-kMaxDistortion.
inline constexpr double kMaxFocalPx = 1e5;
inline constexpr double kMaxDistortion = 10.0;

// One tag on an object. The tag frame has its origin at the tag's centre, x to the right of the
// printed tag, y down it and z into the surface it is stuck on.
struct TagPlacement {
  int id = 0;
  double size_m = 0;  // edge of the black square
  Pose T_object_tag;
};

struct TagLayout {
  std::string name;    // "table", "can"
  std::string family;  // apriltag family name, e.g. "tag36h11"
  std::vector<TagPlacement> tags;

  const TagPlacement* Find(int id) const;
};

// The four corners of a tag in its own frame, in the order the detector reports them:
// bottom-left, bottom-right, top-right, top-left of the printed tag.
std::array<glm::dvec3, 4> TagCornersInTag(double size_m);

struct DetectorSettings {
  std::string family = "tag36h11";
  double quad_decimate = 2.0;  // full-frame passes
  double roi_decimate = 1.0;   // region passes
  double quad_sigma = 0.0;
  bool refine_edges = true;
  double decode_sharpening = 0.25;
  int max_hamming = 1;
  double min_decision_margin = 25.0;
};

struct RoiSettings {
  bool enabled = true;
  double margin_px = 20;
  double margin_sigmas = 4;  // the margin grows by this many predicted standard deviations
  int full_frame_interval = 30;
  double min_size_px = 48;
};

enum class CameraMode { kStatic, kMoving };

struct PoseSettings {
  double ambiguity_ratio = 2.0;
  double max_err_px = 3.0;
  double max_turn_rad = 0.52;  // largest plausible rotation between frames the object is seen in
  double resting_slack_m = 0.01;
  double resting_err_ratio = 1.5;
  double resting_err_slack_px = 0.15;
  double same_rotation_rad = 0;     // two candidate rotations closer than this are one solution
  double resting_tilt_rad = 0;      // an ambiguous low pose this near level rests on a face
  double try_resting_tilt_rad = 0;  // a low pose tilted less is tried as resting
  CameraMode camera_mode = CameraMode::kStatic;
  int static_refine_frames = 60;
  double static_moved_m = 0.005;  // a held camera pose this far off is re-measured
  double static_moved_rad = 0.0087;
};

struct PropSettings {
  double hold_s = 0.25;
  double held_above_m = 0.015;
  double position_noise_m = 1e-4;          // a measurement's standard deviation, per axis
  double rotation_noise_rad = 8.7e-4;      // the same for rotation
  double acceleration_psd = 1e-7;          // white acceleration, m^2/s^3
  double angular_acceleration_psd = 1e-5;  // rad^2/s^3
  double innovation_gate = 3.0;            // standard deviations; beyond, the motion changed
  double start_speed_m_s = 1.0;            // velocity uncertainty when the filter (re)starts
  double start_turn_rad_s = 3.0;
};

struct TrackingDef {
  CameraModel camera;
  TagLayout table;
  TagLayout can;
  // WorldDef::can_size_m (world.toml); the can rests with its centre at half this.
  double can_size_m = 0.0;
  double image_folder_fps = 0;  // the stamps of an image folder's frames (OpenFileSource)
  DetectorSettings detector;
  RoiSettings roi;
  PoseSettings pose;
  PropSettings prop;
};

// The defaults a user's tracking.toml inherits: the data folder's tracking/tracking.toml.
std::filesystem::path DefaultTrackingFile();
// Reads a tracking.toml over DefaultTrackingFile() (a user's file names only what differs: the
// rest is inherited key by key, LoadTomlOver) and the camera (TOML or YAML) and layout files it
// names, each relative to the file that names it. `can_size_m` comes from the world
// (config/default/world.toml). Layout tags must be unique, of the detector's family, and the
// camera's size positive.
Result<TrackingDef> LoadTrackingDef(const std::filesystem::path& tracking_toml, double can_size_m);
// The effective config LoadTrackingDef reads from `tracking_toml`, as TOML with the files it names
// as absolute paths (`kobito track --print-config`); loading that text gives the same TrackingDef.
// Fails as LoadTrackingDef does.
Result<std::string> EffectiveTrackingConfig(const std::filesystem::path& tracking_toml,
                                            double can_size_m);
// A camera file: TOML (camera.toml) or, for .yaml/.yml, OpenCV FileStorage YAML with
// image_width, image_height, camera_matrix (3x3, no skew) and distortion_coefficients (k1, k2,
// p1, p2[, k3], further terms zero) as `kobito calibrate camera` and OpenCV's tools write it.
Result<CameraModel> LoadCameraModel(const std::filesystem::path& file);
// The camera fields of camera.toml (width_px, height_px, fx_px, fy_px, cx_px, cy_px, distortion)
// from table `t`, which records any problem.
CameraModel ReadCameraModel(TableReader t);
Result<TagLayout> LoadTagLayout(const std::filesystem::path& file);
// The table's and the can's layouts of `def` have tags, use the detector's family and share no
// tag id; errors are reported at `where`. Config files and tag-track headers are held to it.
Result<void> CheckLayouts(const TrackingDef& def, const std::string& where);

}  // namespace kobito::tracking
