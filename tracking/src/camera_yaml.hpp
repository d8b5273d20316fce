// Camera models from OpenCV FileStorage YAML (internal: LoadCameraModel picks it by extension).
#pragma once

#include <filesystem>

#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

Result<CameraModel> LoadCameraModelYaml(const std::filesystem::path& file);

}  // namespace kobito::tracking
