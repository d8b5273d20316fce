// Intrinsics written by OpenCV's calibration tools (cv::FileStorage), read into the tracker's
// camera model.
#include <fmt/format.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "kobito/calibration/site_calibration.hpp"

namespace kobito::calibration {

Result<tracking::CameraModel> LoadOpenCvIntrinsics(const std::filesystem::path& file) {
  const std::string name = file.string();
  if (!std::filesystem::is_regular_file(file)) return Fail(name, "no such file");
  try {
    cv::FileStorage fs(name, cv::FileStorage::READ);
    if (!fs.isOpened()) return Fail(name, "cannot read it as OpenCV FileStorage (YAML, XML, JSON)");
    tracking::CameraModel c;
    for (auto [key, value] :
         {std::pair{"image_width", &c.width_px}, {"image_height", &c.height_px}}) {
      const cv::FileNode node = fs[key];
      if (node.empty() || !node.isInt())
        return Fail(name, fmt::format("{}: missing or not an integer", key));
      *value = int(node);
      if (*value < 16 || *value > 16384)
        return Fail(name, fmt::format("{}: {} px is outside 16..16384", key, *value));
    }
    cv::Mat K, d;
    fs["camera_matrix"] >> K;
    if (K.rows != 3 || K.cols != 3 || K.channels() != 1)
      return Fail(name, "camera_matrix: missing or not a 3x3 matrix");
    K.convertTo(K, CV_64F);
    if (!(K.at<double>(0, 0) > 0 && K.at<double>(1, 1) > 0) || K.at<double>(0, 1) != 0 ||
        K.at<double>(1, 0) != 0 || K.at<double>(2, 0) != 0 || K.at<double>(2, 1) != 0 ||
        K.at<double>(2, 2) != 1)
      return Fail(name, "camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
    c.fx_px = K.at<double>(0, 0), c.fy_px = K.at<double>(1, 1);
    c.cx_px = K.at<double>(0, 2), c.cy_px = K.at<double>(1, 2);
    fs["distortion_coefficients"] >> d;
    const int n = int(d.total());
    if (d.empty() || d.channels() != 1 || (d.rows != 1 && d.cols != 1) || n < 4)
      return Fail(name, "distortion_coefficients: missing, or fewer than 4 numbers");
    d.convertTo(d, CV_64F);
    for (int i = 0; i < n; ++i) {
      const double v = d.at<double>(i);
      if (!std::isfinite(v)) return Fail(name, "distortion_coefficients: not finite");
      if (i < 5)
        c.distortion[i] = v;
      else if (v != 0)
        return Fail(name, fmt::format("distortion_coefficients: {} coefficients with non-zero "
                                      "ones beyond k3 (rational or thin-prism model); the tracker "
                                      "uses k1, k2, p1, p2, k3 only: calibrate without them",
                                      n));
    }
    return c;
  } catch (const cv::Exception& e) {
    return Fail(name, fmt::format("cannot read it as OpenCV FileStorage: {}", e.err));
  }
}

}  // namespace kobito::calibration
