// Camera calibration boards (their file: kobito/config/board_def.hpp): the board file checked
// against the tag family, the boards' points in the board frame, and finding them in an image.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/config/board_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/tracking/image.hpp"

namespace kobito::calibration {

enum class BoardKind { kAprilGrid, kChessboard };

// "aprilgrid" or "chessboard".
std::string_view BoardName(BoardKind kind);
// A one-line description of the board as printed, e.g. "aprilgrid 5x7 tag36h11 ids 100-134,
// tags 25.0 mm, gaps 12.5 mm".
std::string DescribeBoard(const BoardDef& def, BoardKind kind);

// Reads a board file (LoadBoardDef with the detector's families, KnownTagFamilies) and checks that
// the AprilGrid's gaps leave room for its tags' white borders.
Result<BoardDef> LoadBoard(const std::filesystem::path& file);

// Every point of the board, indexed by point id: AprilGrid point 4 * (tag id - first_id) + k is
// corner k of the tag in the detector's order (tracking::TagCornersInTag); chessboard point
// row * inner_cols + col. z = 0.
std::vector<glm::dvec3> BoardPoints(const BoardDef& def, BoardKind kind);

// Points of a board found in one image, each with its id and its place on the board.
struct BoardView {
  std::vector<int> point_ids;
  std::vector<glm::dvec2> image_px;  // OpenCV pixel coordinates (centre of pixel (0, 0) is 0, 0)
  std::vector<glm::dvec3> board_m;

  // What else the detector saw (AprilGrid): board tags dropped because a corner lies within the
  // edge margin of the image border (such corners are pulled off by the cut white border), and
  // the ids of tags of the board's family that are not on the board.
  int edge_tags = 0;
  std::vector<int> other_ids;

  size_t size() const { return point_ids.size(); }
  bool empty() const { return point_ids.empty(); }
};

class BoardDetector {
 public:
  // AprilGrid tags with a corner closer than `edge_margin_px` to the image border are dropped.
  static Result<BoardDetector> Create(const BoardDef& def, BoardKind kind, double edge_margin_px);
  ~BoardDetector();
  BoardDetector(BoardDetector&&) noexcept;
  BoardDetector& operator=(BoardDetector&&) noexcept;

  // The board's points in `image`: for the AprilGrid the corners of every board tag found clear
  // of the image border (tags of other ids are listed in other_ids), for the chessboard all
  // inner corners or none (cv::findChessboardCornersSB: a wrong corner count fails in well under
  // a second). Empty if not found.
  BoardView Detect(const tracking::GrayImage& image);

  BoardKind kind() const;

 private:
  struct Impl;
  explicit BoardDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace kobito::calibration
