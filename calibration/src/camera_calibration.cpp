#include "kobito/calibration/camera_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "kobito/tracking/cv_util.hpp"

namespace kobito::calibration {
namespace {

// A view the solve uses: its points (ids, board and image positions), as OpenCV takes them.
struct UsedView {
  int index = 0;  // among the views given
  std::vector<int> ids;
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
};

struct Solve {
  cv::Matx33d K;
  cv::Mat D;  // 1x5
  double rms = 0;
  std::vector<double> view_rms;
  std::vector<std::vector<double>> point_px;  // per view, per point: the reprojection error
  cv::Mat std_dev;                            // 18x1 or fewer, OpenCV's order
};

Result<Solve> SolveOnce(const std::vector<UsedView>& views, cv::Size size) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const UsedView& v : views) object.push_back(v.object), image.push_back(v.image);
  Solve s;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_extrinsics, per_view;
  try {
    s.rms = cv::calibrateCamera(
        object, image, size, K, D, rvecs, tvecs, s.std_dev, std_extrinsics, per_view, 0,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
    if (!std::isfinite(s.rms) || !cv::checkRange(K) || !cv::checkRange(D))
      return Fail("calibration", "the solve did not converge (the views may all look alike)");
    for (size_t i = 0; i < views.size(); ++i) {
      std::vector<cv::Point2f> projected;
      cv::projectPoints(object[i], rvecs[i], tvecs[i], K, D, projected);
      auto& e = s.point_px.emplace_back();
      for (size_t k = 0; k < projected.size(); ++k)
        e.push_back(cv::norm(projected[k] - image[i][k]));
    }
  } catch (const cv::Exception& e) {
    return Fail("calibration", fmt::format("the solve failed: {}", e.err));
  }
  s.K = cv::Matx33d(K);
  s.D = D.reshape(1, 1).clone();
  for (int i = 0; i < per_view.rows; ++i) s.view_rms.push_back(per_view.at<double>(i));
  return s;
}

double Median(std::vector<double> values) {
  std::ranges::sort(values);
  return values[values.size() / 2];
}

std::string MoreViews(int usable, int needed) {
  return fmt::format("{} usable view{} of the board, {} needed: capture {} more", usable,
                     usable == 1 ? "" : "s", needed, needed - usable);
}

// A fit above max_rms_px: every view is bad alike, which a board file that does not describe the
// board in the images does.
std::unexpected<Error> PoorFit(double rms_px, int views, BoardKind kind,
                               const SolveSettings& settings) {
  return Fail(
      std::string(kBoardFileWhere),
      fmt::format("the board in the images does not fit it: the best fit over {} views "
                  "leaves {:.1f} px RMS reprojection error (limit {} px). Check its {} "
                  "against the print (kobito tags print writes the board file a print was "
                  "made from); or the board is bent, or the images come from more than "
                  "one camera or focus setting",
                  views, rms_px, settings.max_rms_px,
                  kind == BoardKind::kAprilGrid ? "rows, cols, first_id, tag_size_m and spacing_m"
                                                : "inner_cols, inner_rows and square_m"));
}

// Drops from `views` the AprilGrid tags whose corners' RMS error is above tag_outlier_ratio x
// the median tag's (and tag_outlier_min_px); a view left with fewer than min_points is rejected
// whole. True if anything was dropped.
bool DropOutlierTags(std::vector<UsedView>& views, const Solve& solved,
                     const SolveSettings& settings, CameraCalibration& out) {
  struct TagError {
    size_t view;
    int tag;
    double rms_px;
  };
  std::vector<TagError> tags;
  for (size_t v = 0; v < views.size(); ++v) {
    const std::vector<int>& ids = views[v].ids;
    for (size_t k = 0; k < ids.size();) {  // a tag's four corners are consecutive
      const int tag = ids[k] / 4;
      double sum2 = 0;
      size_t n = 0;
      for (; k < ids.size() && ids[k] / 4 == tag; ++k, ++n)
        sum2 += solved.point_px[v][k] * solved.point_px[v][k];
      tags.push_back({v, tag, std::sqrt(sum2 / double(n))});
    }
  }
  std::vector<double> rms;
  for (const TagError& t : tags) rms.push_back(t.rms_px);
  const double limit =
      std::max(settings.tag_outlier_ratio * Median(rms), settings.tag_outlier_min_px);
  std::vector<bool> reject_view(views.size(), false);
  bool dropped = false;
  for (const TagError& t : tags) {
    if (t.rms_px <= limit) continue;
    UsedView& v = views[t.view];
    for (size_t k = v.ids.size(); k-- > 0;)
      if (v.ids[k] / 4 == t.tag) {
        v.ids.erase(v.ids.begin() + std::ptrdiff_t(k));
        v.object.erase(v.object.begin() + std::ptrdiff_t(k));
        v.image.erase(v.image.begin() + std::ptrdiff_t(k));
      }
    out.rejected_tags.push_back({v.index, t.tag, t.rms_px});
    reject_view[t.view] = reject_view[t.view] || int(v.ids.size()) < settings.min_points;
    dropped = true;
  }
  for (size_t v = views.size(); v-- > 0;)
    if (reject_view[v]) {
      out.rejected_views.push_back(views[v].index);
      out.rejected_rms_px.push_back(solved.view_rms[v]);
      std::erase_if(out.rejected_tags,
                    [&](const RejectedTag& t) { return t.view == views[v].index; });
      views.erase(views.begin() + std::ptrdiff_t(v));
    }
  return dropped;
}

}  // namespace

Result<CameraCalibration> CalibrateCamera(std::span<const BoardView> views, BoardKind kind,
                                          int width_px, int height_px,
                                          const SolveSettings& settings) {
  std::vector<UsedView> used;
  for (size_t i = 0; i < views.size(); ++i) {
    const BoardView& v = views[i];
    if (int(v.size()) < settings.min_points) continue;
    UsedView& u = used.emplace_back();
    u.index = int(i);
    u.ids = v.point_ids;
    for (size_t k = 0; k < v.size(); ++k) {
      u.object.emplace_back(float(v.board_m[k].x), float(v.board_m[k].y), float(v.board_m[k].z));
      u.image.emplace_back(float(v.image_px[k].x), float(v.image_px[k].y));
    }
  }
  if (int(used.size()) < settings.min_views)
    return Fail("calibration", MoreViews(int(used.size()), settings.min_views));

  CameraCalibration out;
  const cv::Size size(width_px, height_px);
  for (;;) {
    auto solved = SolveOnce(used, size);
    if (!solved) return std::unexpected(solved.error());
    const int n = int(used.size());
    // Too few views left: the fit was poor everywhere, or the rejected views were.
    auto too_few = [&] {
      if (solved->rms > settings.max_rms_px) return PoorFit(solved->rms, n, kind, settings);
      return Fail("calibration",
                  fmt::format("{} after rejecting {} outlier view{} (RMS error above {} x the "
                              "median or {} px): capture sharp views with the board held still",
                              MoreViews(int(used.size()), settings.min_views),
                              out.rejected_views.size(), out.rejected_views.size() == 1 ? "" : "s",
                              settings.outlier_ratio, settings.max_view_rms_px));
    };
    const auto worst = std::ranges::max_element(solved->view_rms);
    const size_t w = size_t(worst - solved->view_rms.begin());
    auto reject_worst = [&] {
      out.rejected_views.push_back(used[w].index);
      out.rejected_rms_px.push_back(*worst);
      std::erase_if(out.rejected_tags,
                    [&](const RejectedTag& t) { return t.view == used[w].index; });
      used.erase(used.begin() + std::ptrdiff_t(w));
    };
    // The worst tags against the others first (one bad tag need not cost its view), then the
    // worst view against the others, then the absolute limits.
    const bool dropped =
        kind == BoardKind::kAprilGrid && DropOutlierTags(used, *solved, settings, out);
    const bool outlier =
        !dropped && *worst > std::max(settings.outlier_ratio * Median(solved->view_rms),
                                      settings.outlier_min_px);
    if (outlier) reject_worst();
    if (dropped || outlier) {
      if (int(used.size()) < settings.min_views) return too_few();
      continue;
    }
    if (solved->rms > settings.max_rms_px) return PoorFit(solved->rms, n, kind, settings);
    if (*worst > settings.max_view_rms_px) {
      reject_worst();
      if (int(used.size()) < settings.min_views) return too_few();
      continue;
    }
    CameraModel& c = out.camera;
    c.width_px = width_px;
    c.height_px = height_px;
    c.fx_px = solved->K(0, 0);
    c.fy_px = solved->K(1, 1);
    c.cx_px = solved->K(0, 2);
    c.cy_px = solved->K(1, 2);
    for (int i = 0; i < 5; ++i) c.distortion[size_t(i)] = solved->D.at<double>(i);
    out.rms_px = solved->rms;
    for (const UsedView& u : used) {
      out.used_views.push_back(u.index);
      out.points += int(u.ids.size());
    }
    out.view_rms_px = solved->view_rms;
    for (int i = 0; i < 9 && i < int(solved->std_dev.total()); ++i)
      out.std_dev[size_t(i)] = solved->std_dev.at<double>(i);
    return out;
  }
}

Result<BoardFit> FitBoard(const CameraModel& camera, const BoardView& view) {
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
  const CameraModel& c = r.camera;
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
