#include "kobito/calibration/board.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "kobito/config/tracking_def.hpp"
#include "kobito/tracking/cv_util.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tag_pattern.hpp"

namespace kobito::calibration {

std::string_view BoardName(BoardKind kind) {
  return kind == BoardKind::kAprilGrid ? "aprilgrid" : "chessboard";
}

std::string DescribeBoard(const BoardDef& def, BoardKind kind) {
  if (kind == BoardKind::kAprilGrid) {
    const AprilGridDef& g = def.aprilgrid;
    return fmt::format("aprilgrid {}x{} {} ids {}-{}, tags {:.1f} mm, gaps {:.1f} mm", g.rows,
                       g.cols, g.family, g.first_id, g.first_id + g.TagCount() - 1,
                       g.tag_size_m * 1e3, g.spacing_m * 1e3);
  }
  const ChessboardDef& c = def.chessboard;
  return fmt::format("chessboard {}x{} inner corners, squares {:.1f} mm", c.inner_cols,
                     c.inner_rows, c.square_m * 1e3);
}

Result<BoardDef> LoadBoard(const std::filesystem::path& file) {
  auto def = LoadBoardDef(file, tracking::KnownTagFamilies());
  if (!def) return def;
  const AprilGridDef& g = def->aprilgrid;
  auto pattern = tracking::MakeTagPattern(g.family, 0);
  if (!pattern) return std::unexpected(pattern.error());
  // Neighbouring tags' white borders must not overlap a black square.
  const double border_m =
      g.tag_size_m * (pattern->total_cells - pattern->black_cells) / (2.0 * pattern->black_cells);
  if (g.spacing_m < 2 * border_m - 1e-9)
    return Fail(g.spacing_where,
                fmt::format("{:.4f} m leaves no room for the tags' white borders (at least "
                            "{:.4f} m for {} tags of {:.4f} m)",
                            g.spacing_m, 2 * border_m, g.family, g.tag_size_m));
  return def;
}

std::vector<glm::dvec3> BoardPoints(const BoardDef& def, BoardKind kind) {
  std::vector<glm::dvec3> points;
  if (kind == BoardKind::kAprilGrid) {
    const AprilGridDef& g = def.aprilgrid;
    const auto corners = tracking::TagCornersInTag(g.tag_size_m);
    for (int row = 0; row < g.rows; ++row)
      for (int col = 0; col < g.cols; ++col)
        for (const glm::dvec3& c : corners)
          points.push_back(glm::dvec3(g.TagCentre(row, col), 0.0) + c);
  } else {
    const ChessboardDef& c = def.chessboard;
    for (int row = 0; row < c.inner_rows; ++row)
      for (int col = 0; col < c.inner_cols; ++col)
        points.emplace_back(col * c.square_m, row * c.square_m, 0.0);
  }
  return points;
}

struct BoardDetector::Impl {
  BoardDef def;
  BoardKind kind;
  double edge_margin_px = 0;
  std::vector<glm::dvec3> points;
  std::optional<tracking::TagDetector> tags;
};

BoardDetector::BoardDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BoardDetector::~BoardDetector() = default;
BoardDetector::BoardDetector(BoardDetector&&) noexcept = default;
BoardDetector& BoardDetector::operator=(BoardDetector&&) noexcept = default;

BoardKind BoardDetector::kind() const { return impl_->kind; }

Result<BoardDetector> BoardDetector::Create(const BoardDef& def, BoardKind kind,
                                            double edge_margin_px) {
  auto impl = std::make_unique<Impl>();
  impl->def = def;
  impl->kind = kind;
  impl->edge_margin_px = edge_margin_px;
  impl->points = BoardPoints(def, kind);
  if (kind == BoardKind::kAprilGrid) {
    // The tracker's detector (the default tracking.toml's), with the board's family and decimation.
    auto tracking = LoadTrackingDef(DefaultTrackingFile(), tracking::KnownTagFamilies());
    if (!tracking) return std::unexpected(tracking.error());
    DetectorSettings settings = tracking->detector;
    settings.family = def.aprilgrid.family;
    settings.quad_decimate = def.aprilgrid.quad_decimate;
    auto detector = tracking::TagDetector::Create(settings);
    if (!detector) return std::unexpected(detector.error());
    impl->tags.emplace(std::move(*detector));
  }
  return BoardDetector(std::move(impl));
}

BoardView BoardDetector::Detect(const tracking::GrayImage& image) {
  BoardView view;
  auto add = [&](int id, glm::dvec2 px) {
    view.point_ids.push_back(id);
    view.image_px.push_back(px);
    view.board_m.push_back(impl_->points[size_t(id)]);
  };
  if (impl_->kind == BoardKind::kAprilGrid) {
    const AprilGridDef& g = impl_->def.aprilgrid;
    const double m = impl_->edge_margin_px;
    auto at_edge = [&](glm::dvec2 p) {
      return p.x < m || p.y < m || p.x > image.width - 1 - m || p.y > image.height - 1 - m;
    };
    for (const tracking::TagDetection& d : impl_->tags->Detect(image)) {
      const int index = d.id - g.first_id;
      if (index < 0 || index >= g.TagCount()) {
        view.other_ids.push_back(d.id);
      } else if (std::ranges::any_of(d.corners_px, at_edge)) {
        ++view.edge_tags;
      } else {
        for (int k = 0; k < 4; ++k) add(4 * index + k, d.corners_px[size_t(k)]);
      }
    }
    std::ranges::sort(view.other_ids);
    return view;
  }
  const ChessboardDef& c = impl_->def.chessboard;
  std::vector<cv::Point2f> corners;
  const cv::Mat gray = tracking::View(image);
  try {
    // The sector-based detector: bounded time whatever the image (findChessboardCorners spends
    // tens of seconds on an image whose board has another corner count).
    const bool found = cv::findChessboardCornersSB(gray, cv::Size(c.inner_cols, c.inner_rows),
                                                   corners, cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found || corners.size() != impl_->points.size()) return view;
    // The refinement window stays inside one square: a third of the closest corner spacing.
    double spacing = 1e9;
    for (int row = 0; row < c.inner_rows; ++row)
      for (int col = 0; col + 1 < c.inner_cols; ++col) {
        const size_t i = size_t(row * c.inner_cols + col);
        spacing = std::min(spacing, double(cv::norm(corners[i + 1] - corners[i])));
      }
    const int half = std::clamp(int(spacing / 3), 2, 7);
    cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 40, 0.001));
  } catch (const cv::Exception&) {
    return view;  // an image OpenCV cannot search is one without a board
  }
  for (size_t i = 0; i < corners.size(); ++i) add(int(i), {corners[i].x, corners[i].y});
  return view;
}

}  // namespace kobito::calibration
