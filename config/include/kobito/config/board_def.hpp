// The camera calibration boards (config/default/calibration/board.toml, docs/calibration.md): an
// AprilGrid (a grid of AprilTags, usable when only partly in view) and a plain chessboard. A board
// file describes one board pair and is read whole. The calibration module finds them in images
// and checks the AprilGrid's gaps against its tag family's white border
// (kobito/calibration/board.hpp, LoadBoard).
//
// Board frame: origin at the top-left corner of the printed pattern (AprilGrid: of the first
// tag's black square; chessboard: the top-left inner corner), x right, y down, z into the board;
// metres.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <string>

#include "kobito/config/error.hpp"
#include "kobito/config/tracking_def.hpp"

namespace kobito {

struct AprilGridDef {
  std::string family;
  int rows = 0, cols = 0;
  double tag_size_m = 0;  // edge of a tag's black square
  double spacing_m = 0;   // gap between neighbouring black squares
  int first_id = 0;       // ids first_id.. row by row from the top left
  double quad_decimate = 0;
  // "file:line: aprilgrid.spacing_m", for the check of the gaps against the family's border.
  std::string spacing_where;

  int TagCount() const { return rows * cols; }
  // The board frame position of the centre of the tag in `row`, `col`.
  glm::dvec2 TagCentre(int row, int col) const;
};

struct ChessboardDef {
  int inner_cols = 0, inner_rows = 0;  // corners where four squares meet
  double square_m = 0;
};

struct BoardDef {
  AprilGridDef aprilgrid;
  ChessboardDef chessboard;
};

// The embedded default: calibration/board.toml of DefaultDataDir().
std::filesystem::path DefaultBoardFile();

// Reads a board file whole (every field required); the AprilGrid's family must be one of
// `families` and its ids within the family's. Errors name file:line: field.
Result<BoardDef> LoadBoardDef(const std::filesystem::path& file, const TagFamilies& families);

}  // namespace kobito
