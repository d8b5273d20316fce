// libFuzzer target for camera files in OpenCV FileStorage format (YAML, and the XML and JSON
// OpenCV's reader also detects), read as tracking.toml's `camera = "….yaml"` reads them: any
// bytes must give a camera model inside the limits camera.toml has, or an error naming the file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz/scratch_file.hpp"
#include "kobito/tracking/tracking_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace kobito;
  using kobito::tracking::LoadCameraModel;
  static const std::filesystem::path file = kobito::fuzz::ScratchDir() / "camera.yaml";
  kobito::fuzz::WriteInput(file, data, size);
  auto camera = LoadCameraModel(file);
  if (!camera) {
    if (camera.error().where.rfind(file.string(), 0) != 0) std::abort();  // errors name the file
    return 0;
  }
  const CameraModel& c = *camera;
  const bool sane = c.fx_px > 0 && c.fx_px <= kMaxFocalPx && c.fy_px > 0 &&
                    c.fy_px <= kMaxFocalPx && c.cx_px >= 0 && c.cx_px <= c.width_px &&
                    c.cy_px >= 0 && c.cy_px <= c.height_px;
  if (!sane) std::abort();
  for (double d : c.distortion)
    if (!(std::abs(d) <= kMaxDistortion)) std::abort();
  return 0;
}
