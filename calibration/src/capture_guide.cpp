// Capture guidance (capture_guide.hpp). Distance and tilt come from the board's pose through a
// rough camera (focal length = image width, no distortion): the apparent size and the tilt of
// the board do not depend much on the focal length guessed, and nothing better is known before
// the calibration.
#include "kobito/calibration/capture_guide.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/trigonometric.hpp>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "kobito/calibration/camera_calibration.hpp"
#include "kobito/tracking/cv_util.hpp"

namespace kobito::calibration {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kDistanceNames[] = {"far", "mid-range", "near"};
constexpr const char* kTiltNames[] = {"facing the camera", "left side nearer", "right side nearer",
                                      "top nearer", "bottom nearer"};

// Mean distance between the points two views share; infinite if they share none.
double MeanMotion(const BoardView& a, const BoardView& b) {
  std::map<int, glm::dvec2> at;
  for (size_t i = 0; i < a.size(); ++i) at[a.point_ids[i]] = a.image_px[i];
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < b.size(); ++i)
    if (auto it = at.find(b.point_ids[i]); it != at.end()) {
      sum += glm::length(it->second - b.image_px[i]);
      ++n;
    }
  return n ? sum / n : kInf;
}

std::string RegionName(int col, int cols, int row, int rows) {
  static const std::vector<std::vector<std::string>> kNames = {
      {}, {""}, {"top", "bottom"}, {"top", "middle", "bottom"}};
  static const std::vector<std::vector<std::string>> kColNames = {
      {},
      {""},
      {"left", "right"},
      {"left", "centre", "right"},
      {"left", "centre-left", "centre-right", "right"}};
  const std::string r = rows < int(kNames.size()) ? kNames[size_t(rows)][size_t(row)]
                                                  : fmt::format("row {}", row + 1);
  const std::string c = cols < int(kColNames.size()) ? kColNames[size_t(cols)][size_t(col)]
                                                     : fmt::format("column {}", col + 1);
  if (r.empty()) return c;
  if (c.empty()) return r;
  return r + " " + c;
}

}  // namespace

std::string_view DistanceName(int bin) { return kDistanceNames[bin]; }
std::string_view TiltName(int bin) { return kTiltNames[bin]; }

double Sharpness(const tracking::GrayImage& image, const BoardView& view) {
  if (view.empty()) return 0;
  double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
  for (const glm::dvec2& p : view.image_px)
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  const cv::Rect box = cv::Rect(cv::Point(int(std::floor(x0)), int(std::floor(y0))),
                                cv::Point(int(std::ceil(x1)) + 1, int(std::ceil(y1)) + 1)) &
                       cv::Rect(0, 0, image.width, image.height);
  if (box.width < 3 || box.height < 3) return 0;
  cv::Mat laplacian;
  cv::Laplacian(tracking::View(image)(box), laplacian, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(laplacian, mean, stddev);
  return stddev[0] * stddev[0];
}

CaptureGuide::CaptureGuide(const CaptureSettings& settings, const BoardDef& def, BoardKind kind,
                           int width_px, int height_px)
    : settings_(settings),
      width_px_(width_px),
      height_px_(height_px),
      region_points_(size_t(settings.grid_cols * settings.grid_rows)) {
  double lo = kInf, hi = -kInf;
  for (const glm::dvec3& p : BoardPoints(def, kind)) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
  board_width_m_ = hi - lo;
}

size_t CaptureGuide::RegionOf(const glm::dvec2& p) const {
  const int col =
      std::clamp(int(p.x / width_px_ * settings_.grid_cols), 0, settings_.grid_cols - 1);
  const int row =
      std::clamp(int(p.y / height_px_ * settings_.grid_rows), 0, settings_.grid_rows - 1);
  return size_t(row * settings_.grid_cols + col);
}

CaptureGuide::Bins CaptureGuide::Classify(const BoardView& view) const {
  CameraModel rough;
  rough.width_px = width_px_;
  rough.height_px = height_px_;
  rough.fx_px = rough.fy_px = width_px_;
  rough.cx_px = (width_px_ - 1) / 2.0;
  rough.cy_px = (height_px_ - 1) / 2.0;
  Bins bins{1, -1};
  auto fit = FitBoard(rough, view);
  if (!fit) return bins;
  const Pose& T = fit->T_camera_board;
  const double apparent = board_width_m_ * rough.fx_px / T.p.z / width_px_;
  bins.distance = apparent < settings_.far_below ? 0 : apparent >= settings_.near_from ? 2 : 1;
  const glm::dvec3 n = T.q * glm::dvec3(0, 0, 1);  // into the board, away from the camera
  const double tilt = glm::degrees(std::acos(std::clamp(std::abs(n.z), 0.0, 1.0)));
  if (tilt <= settings_.frontal_deg)
    bins.tilt = 0;
  else if (tilt >= settings_.tilt_deg)
    // n.x > 0: the plane comes nearer towards the image's right.
    bins.tilt = std::abs(n.x) >= std::abs(n.y) ? (n.x * n.z < 0 ? 1 : 2) : (n.y * n.z < 0 ? 3 : 4);
  return bins;
}

bool CaptureGuide::AddsCoverage(const BoardView& view) const {
  const Bins bins = Classify(view);
  if (distance_views_[size_t(bins.distance)] == 0) return true;
  if (bins.tilt >= 0 && tilt_views_[size_t(bins.tilt)] == 0) return true;
  return std::ranges::any_of(view.image_px,
                             [&](const glm::dvec2& p) { return region_points_[RegionOf(p)] == 0; });
}

void CaptureGuide::Record(const BoardView& view) {
  const Bins bins = Classify(view);
  ++distance_views_[size_t(bins.distance)];
  if (bins.tilt >= 0) ++tilt_views_[size_t(bins.tilt)];
  for (const glm::dvec2& p : view.image_px) ++region_points_[RegionOf(p)];
  views_.push_back(view);
}

void CaptureGuide::Add(const BoardView& view) { Record(view); }

FrameCheck CaptureGuide::Offer(const BoardView& view, double sharpness) {
  FrameCheck check;
  check.sharpness = sharpness;
  if (int(view.size()) < settings_.min_points) {
    last_ = {};
    check.motion_px = check.new_px = kInf;
    check.text = view.empty() ? "no board in view"
                              : fmt::format("too little of the board ({} points, {} needed)",
                                            view.size(), settings_.min_points);
    return check;
  }
  check.motion_px = MeanMotion(last_, view);
  last_ = view;
  check.new_px = kInf;
  for (const BoardView& v : views_) check.new_px = std::min(check.new_px, MeanMotion(v, view));
  if (sharpness < settings_.min_sharpness) {
    check.verdict = Verdict::kBlurred;
    check.text = fmt::format("blurred (sharpness {:.0f}, {:.0f} needed): hold still, focus, light",
                             sharpness, settings_.min_sharpness);
  } else if (!(check.motion_px <= settings_.still_px)) {
    check.verdict = Verdict::kMoving;
    check.text = std::isinf(check.motion_px)
                     ? std::string("board found: hold it still")
                     : fmt::format("moving ({:.1f} px/frame): hold still", check.motion_px);
  } else if (check.new_px < settings_.new_px && !AddsCoverage(view)) {
    check.verdict = Verdict::kNotNew;
    check.text =
        fmt::format("already captured ({:.0f} px from a view): move the board", check.new_px);
  } else {
    Record(view);
    check.verdict = Verdict::kCaptured;
    check.text = fmt::format("captured view {} ({} points, sharpness {:.0f})", views_.size(),
                             view.size(), sharpness);
  }
  return check;
}

bool CaptureGuide::Complete() const {
  return Missing().empty() && int(views_.size()) >= settings_.enough_views;
}

std::string CaptureGuide::Missing() const {
  std::vector<std::string> parts;
  std::vector<std::string> names;
  for (int row = 0; row < settings_.grid_rows; ++row)
    for (int col = 0; col < settings_.grid_cols; ++col)
      if (region_points_[size_t(row * settings_.grid_cols + col)] < settings_.points_per_region)
        names.push_back(RegionName(col, settings_.grid_cols, row, settings_.grid_rows));
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (!names.empty()) parts.push_back("image regions: " + join(names));
  names.clear();
  for (int i = 0; i < 3; ++i)
    if (distance_views_[size_t(i)] == 0) names.emplace_back(kDistanceNames[i]);
  if (!names.empty()) parts.push_back("distances: " + join(names));
  names.clear();
  for (int i = 0; i < 5; ++i)
    if (tilt_views_[size_t(i)] == 0) names.emplace_back(kTiltNames[i]);
  if (!names.empty()) parts.push_back("tilts: " + join(names));
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

std::string CaptureGuide::GridText() const {
  std::string out = fmt::format("board points captured per image region ({} cover one):\n",
                                settings_.points_per_region);
  for (int row = 0; row < settings_.grid_rows; ++row) {
    out += "  ";
    for (int col = 0; col < settings_.grid_cols; ++col) {
      const int n = region_points_[size_t(row * settings_.grid_cols + col)];
      out +=
          n >= settings_.points_per_region ? fmt::format("[{:>5}]", n) : fmt::format("[{:>4}!]", n);
    }
    out += '\n';
  }
  return out;
}

Coverage CaptureGuide::GetCoverage() const {
  Coverage c;
  c.cols = settings_.grid_cols, c.rows = settings_.grid_rows;
  c.distance_views = distance_views_, c.tilt_views = tilt_views_;
  for (const int n : region_points_)
    c.regions.push_back(std::min(1.0, double(n) / settings_.points_per_region));
  return c;
}

std::array<glm::dvec2, 2> CaptureGuide::RegionBounds(int col, int row) const {
  // The inverse of RegionOf.
  const glm::dvec2 step(double(width_px_) / settings_.grid_cols,
                        double(height_px_) / settings_.grid_rows);
  return {step * glm::dvec2(col, row), step * glm::dvec2(col + 1, row + 1)};
}

}  // namespace kobito::calibration
