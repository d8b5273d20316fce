#include "kobito/calibration/camera_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "kobito/tracking/cv_util.hpp"

namespace kobito::calibration {
namespace {

struct Solve {
  cv::Matx33d K;
  cv::Mat D;  // 1x5
  double rms = 0;
  std::vector<double> view_rms;
  cv::Mat std_dev;  // 18x1 or fewer, OpenCV's order
};

Result<Solve> SolveOnce(const std::vector<std::vector<cv::Point3f>>& object,
                        const std::vector<std::vector<cv::Point2f>>& image, cv::Size size) {
  Solve s;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_extrinsics, per_view;
  try {
    s.rms = cv::calibrateCamera(
        object, image, size, K, D, rvecs, tvecs, s.std_dev, std_extrinsics, per_view, 0,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  } catch (const cv::Exception& e) {
    return Fail("calibration", fmt::format("the solve failed: {}", e.err));
  }
  if (!std::isfinite(s.rms) || !cv::checkRange(K) || !cv::checkRange(D))
    return Fail("calibration", "the solve did not converge (the views may all look alike)");
  s.K = cv::Matx33d(K);
  s.D = D.reshape(1, 1).clone();
  for (int i = 0; i < per_view.rows; ++i) s.view_rms.push_back(per_view.at<double>(i));
  return s;
}

std::string MoreViews(int usable, int needed) {
  return fmt::format("{} usable view{} of the board, {} needed: capture {} more", usable,
                     usable == 1 ? "" : "s", needed, needed - usable);
}

}  // namespace

Result<CameraCalibration> CalibrateCamera(std::span<const BoardView> views, int width_px,
                                          int height_px, const SolveSettings& settings) {
  std::vector<int> used;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (size_t i = 0; i < views.size(); ++i) {
    const BoardView& v = views[i];
    if (int(v.size()) < settings.min_points) continue;
    used.push_back(int(i));
    auto& o = object.emplace_back();
    auto& p = image.emplace_back();
    for (size_t k = 0; k < v.size(); ++k) {
      o.emplace_back(float(v.board_m[k].x), float(v.board_m[k].y), float(v.board_m[k].z));
      p.emplace_back(float(v.image_px[k].x), float(v.image_px[k].y));
    }
  }
  if (int(used.size()) < settings.min_views)
    return Fail("calibration", MoreViews(int(used.size()), settings.min_views));

  CameraCalibration out;
  const cv::Size size(width_px, height_px);
  for (;;) {
    auto solved = SolveOnce(object, image, size);
    if (!solved) return std::unexpected(solved.error());
    std::vector<double> sorted = solved->view_rms;
    std::ranges::sort(sorted);
    const double median = sorted[sorted.size() / 2];
    const auto worst = std::ranges::max_element(solved->view_rms);
    const size_t w = size_t(worst - solved->view_rms.begin());
    if (*worst > std::max(settings.outlier_ratio * median, settings.outlier_min_px)) {
      out.rejected_views.push_back(used[w]);
      out.rejected_rms_px.push_back(*worst);
      used.erase(used.begin() + std::ptrdiff_t(w));
      object.erase(object.begin() + std::ptrdiff_t(w));
      image.erase(image.begin() + std::ptrdiff_t(w));
      if (int(used.size()) < settings.min_views)
        return Fail(
            "calibration",
            fmt::format("{} after rejecting {} outlier view{} (RMS error above {} x the "
                        "median): capture sharp views with the board held still",
                        MoreViews(int(used.size()), settings.min_views), out.rejected_views.size(),
                        out.rejected_views.size() == 1 ? "" : "s", settings.outlier_ratio));
      continue;
    }
    tracking::CameraModel& c = out.camera;
    c.width_px = width_px;
    c.height_px = height_px;
    c.fx_px = solved->K(0, 0);
    c.fy_px = solved->K(1, 1);
    c.cx_px = solved->K(0, 2);
    c.cy_px = solved->K(1, 2);
    for (int i = 0; i < 5; ++i) c.distortion[size_t(i)] = solved->D.at<double>(i);
    out.rms_px = solved->rms;
    out.used_views = used;
    out.view_rms_px = solved->view_rms;
    for (const auto& o : object) out.points += int(o.size());
    for (int i = 0; i < 9 && i < int(solved->std_dev.total()); ++i)
      out.std_dev[size_t(i)] = solved->std_dev.at<double>(i);
    return out;
  }
}

Result<BoardFit> FitBoard(const tracking::CameraModel& camera, const BoardView& view) {
  if (view.size() < 4) return Fail("board fit", "fewer than 4 board points");
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t k = 0; k < view.size(); ++k) {
    object.emplace_back(view.board_m[k].x, view.board_m[k].y, view.board_m[k].z);
    image.emplace_back(view.image_px[k].x, view.image_px[k].y);
  }
  const cv::Matx33d K = tracking::CameraMatrix(camera);
  const cv::Mat D = tracking::DistortionVector(camera);
  cv::Vec3d rvec, tvec;
  std::vector<cv::Point2d> projected;
  try {
    if (!cv::solvePnP(object, image, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE))
      return Fail("board fit", "no pose fits the board points");
    cv::solvePnPRefineLM(object, image, K, D, rvec, tvec);
    cv::projectPoints(object, rvec, tvec, K, D, projected);
  } catch (const cv::Exception& e) {
    return Fail("board fit", fmt::format("no pose fits the board points: {}", e.err));
  }
  BoardFit fit;
  fit.T_camera_board = tracking::FromRvecTvec(rvec, tvec);
  double sum = 0, sum2 = 0;
  for (size_t k = 0; k < image.size(); ++k) {
    const double e = cv::norm(projected[k] - image[k]);
    sum += e;
    sum2 += e * e;
  }
  fit.mean_px = sum / double(image.size());
  fit.rms_px = std::sqrt(sum2 / double(image.size()));
  return fit;
}

std::string CameraYaml(const CameraCalibration& r, const std::string& board,
                       const std::string& date) {
  const tracking::CameraModel& c = r.camera;
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment(
      "Camera intrinsics from kobito calibrate camera: OpenCV's pinhole model with "
      "radial-tangential distortion (k1, k2, p1, p2, k3); pixel (0, 0) is the centre "
      "of the top-left pixel.");
  fs << "date" << date;
  fs << "board" << board;
  fs << "image_width" << c.width_px;
  fs << "image_height" << c.height_px;
  fs << "camera_matrix" << cv::Mat(tracking::CameraMatrix(c));
  fs << "distortion_coefficients" << tracking::DistortionVector(c);
  fs.writeComment("RMS reprojection error over all points of the views used, px");
  fs << "rms" << r.rms_px;
  fs << "views" << int(r.used_views.size());
  fs << "points" << r.points;
  fs.writeComment("one standard deviation of fx, fy, cx, cy (px), k1, k2, p1, p2, k3");
  fs << "std_deviations" << cv::Mat(1, 9, CV_64F, const_cast<double*>(r.std_dev.data()));
  fs.writeComment("per used view: its index among the views offered, and its RMS error (px)");
  fs << "used_views" << r.used_views;
  fs << "per_view_rms" << r.view_rms_px;
  fs << "rejected_views" << r.rejected_views;
  return fs.releaseAndGetString();
}

}  // namespace kobito::calibration
