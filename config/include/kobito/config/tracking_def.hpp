// The tracking files (config/default/tracking/): tracking.toml (detector, ROI, pose and prop-state
// settings, and the files it names: the camera and the tag layouts of the table and the can),
// camera.toml and the layouts (table_tags.toml, can_tags.toml). Loaded from TOML with errors that
// name file, line and field; every value is a file's. The tracking module builds its
// TrackingConfig from these (kobito/tracking/tracking_config.hpp: an OpenCV YAML camera, the
// checks across files).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/reader.hpp"
#include "kobito/config/types.hpp"

namespace kobito {

// OpenCV's pinhole camera with plumb-bob distortion (camera.toml). Pixel (0, 0) is the centre of
// the top-left pixel; the camera frame is x right, y down, z forward.
struct CameraModel {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  std::array<double, 5> distortion{};  // k1, k2, p1, p2, k3

  bool operator==(const CameraModel&) const = default;
};

// What every camera file (camera.toml, an OpenCV camera.yaml) is held to: focal lengths in
// (0, kMaxFocalPx] (kMaxFocalPx is a field of view of about 1 degree at 2000 px), the principal
// point in the image (0..width_px, 0..height_px) and distortion coefficients within
// +-kMaxDistortion.
inline constexpr double kMaxFocalPx = 1e5;
inline constexpr double kMaxDistortion = 10.0;

// The camera fields of camera.toml (width_px, height_px, fx_px, fy_px, cx_px, cy_px, distortion)
// from table `t`, which records any problem.
CameraModel ReadCameraModel(TableReader t);
// A camera.toml, read whole (a camera file describes one camera: every field is required).
Result<CameraModel> LoadCameraToml(const std::filesystem::path& file);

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

// The tag families a detector knows: name -> number of codes (ids 0..codes-1). The tracking module
// gives its own (kobito/tracking/detector.hpp, KnownTagFamilies).
using TagFamilies = std::map<std::string, int, std::less<>>;

// A layout file (table_tags.toml, can_tags.toml), read whole: a name, one of `families`, unique
// tag ids within the family's.
Result<TagLayout> LoadTagLayout(const std::filesystem::path& file, const TagFamilies& families);

struct DetectorSettings {
  std::string family;
  double quad_decimate = 0;  // full-frame passes
  double roi_decimate = 0;   // region passes
  double quad_sigma = 0;
  bool refine_edges = false;
  double decode_sharpening = 0;
  int max_hamming = 0;
  double min_decision_margin = 0;

  bool operator==(const DetectorSettings&) const = default;
};

struct RoiSettings {
  bool enabled = false;
  double margin_px = 0;
  double margin_sigmas = 0;  // the margin grows by this many predicted standard deviations
  int full_frame_interval = 0;
  double min_size_px = 0;

  bool operator==(const RoiSettings&) const = default;
};

enum class CameraMode { kStatic, kMoving };

struct PoseSettings {
  double ambiguity_ratio = 0;
  double max_err_px = 0;
  double max_turn_rad = 0;  // largest plausible rotation between frames the object is seen in
  double resting_slack_m = 0;
  double resting_err_ratio = 0;
  double resting_err_slack_px = 0;
  double same_rotation_rad = 0;     // two candidate rotations closer than this are one solution
  double resting_tilt_rad = 0;      // an ambiguous low pose this near level rests on a face
  double try_resting_tilt_rad = 0;  // a low pose tilted less is tried as resting
  CameraMode camera_mode = CameraMode::kStatic;
  int static_refine_frames = 0;
  double static_moved_m = 0;  // a held camera pose this far off is re-measured
  double static_moved_rad = 0;

  bool operator==(const PoseSettings&) const = default;
};

struct PropSettings {
  double hold_s = 0;
  double held_above_m = 0;
  double position_noise_m = 0;          // a measurement's standard deviation, per axis
  double rotation_noise_rad = 0;        // the same for rotation
  double acceleration_psd = 0;          // white acceleration, m^2/s^3
  double angular_acceleration_psd = 0;  // rad^2/s^3
  double innovation_gate = 0;           // standard deviations; beyond, the motion changed
  double start_speed_m_s = 0;           // velocity uncertainty when the filter (re)starts
  double start_turn_rad_s = 0;

  bool operator==(const PropSettings&) const = default;
};

// tracking.toml: the settings, and the files it names (resolved against the file naming them).
struct TrackingDef {
  std::filesystem::path camera_file, table_layout_file, can_layout_file;
  double image_folder_fps = 0;  // the stamps of an image folder's frames (OpenFileSource)
  DetectorSettings detector;
  RoiSettings roi;
  PoseSettings pose;
  PropSettings prop;
  // The effective file as TOML, the files it names as absolute paths (`kobito track
  // --print-config`): loading this text gives the same TrackingDef.
  std::string effective_toml;
};

// The defaults a user's tracking.toml inherits: the data folder's tracking/tracking.toml.
std::filesystem::path DefaultTrackingFile();
// Reads a tracking.toml over DefaultTrackingFile() (a user's file names only what differs: the
// rest is inherited key by key, LoadTomlOver); the detector's family must be one of `families`.
// The files it names are not read here.
Result<TrackingDef> LoadTrackingDef(const std::filesystem::path& tracking_toml,
                                    const TagFamilies& families);

}  // namespace kobito
