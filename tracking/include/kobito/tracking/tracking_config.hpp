// What tracking runs with: tracking.toml's settings (kobito/config/tracking_def.hpp), the camera
// model and the table's and the can's tag layouts of the files it names, held to the checks
// across them.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "kobito/config/error.hpp"
#include "kobito/config/tracking_def.hpp"

namespace kobito::tracking {

// The four corners of a tag in its own frame, in the order the detector reports them:
// bottom-left, bottom-right, top-right, top-left of the printed tag.
std::array<glm::dvec3, 4> TagCornersInTag(double size_m);

struct TrackingConfig {
  CameraModel camera;
  TagLayout table;
  TagLayout can;
  double can_size_m = 0;        // from world.toml; the can rests with its centre at half this
  double image_folder_fps = 0;  // tracking.toml [image_folder] fps
  DetectorSettings detector;
  RoiSettings roi;
  PoseSettings pose;
  PropSettings prop;
};

// Reads a tracking.toml (LoadTrackingDef: over the defaults) and the camera (TOML or YAML) and
// layout files it names, each relative to the file that names it. `can_size_m` comes from the
// world (config/default/world.toml). Layout tags must be unique, of the detector's family, and
// the camera's size positive.
Result<TrackingConfig> LoadTrackingConfig(const std::filesystem::path& tracking_toml,
                                          double can_size_m);
// The effective config LoadTrackingConfig reads from `tracking_toml`, as TOML with the files it
// names as absolute paths (`kobito track --print-config`); loading that text gives the same
// TrackingConfig. Fails as LoadTrackingConfig does.
Result<std::string> EffectiveTrackingConfig(const std::filesystem::path& tracking_toml,
                                            double can_size_m);
// A camera file: TOML (camera.toml, LoadCameraToml) or, for .yaml/.yml, OpenCV FileStorage YAML
// with image_width, image_height, camera_matrix (3x3, no skew) and distortion_coefficients (k1,
// k2, p1, p2[, k3], further terms zero) as `kobito calibrate camera` and OpenCV's tools write it.
Result<CameraModel> LoadCameraModel(const std::filesystem::path& file);
// A layout file of one of the detector's families (LoadTagLayout with KnownTagFamilies()).
Result<TagLayout> LoadTagLayout(const std::filesystem::path& file);
// The table's and the can's layouts of `def` have tags, use the detector's family and share no
// tag id; errors are reported at `where`. Config files and tag-track headers are held to it.
Result<void> CheckLayouts(const TrackingConfig& def, const std::string& where);

}  // namespace kobito::tracking
