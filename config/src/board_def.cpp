#include "kobito/config/board_def.hpp"

#include <fmt/format.h>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {

glm::dvec2 AprilGridDef::TagCentre(int row, int col) const {
  const double pitch = tag_size_m + spacing_m;
  return {col * pitch + tag_size_m / 2, row * pitch + tag_size_m / 2};
}

std::filesystem::path DefaultBoardFile() { return DefaultDataDir() / "calibration" / "board.toml"; }

Result<BoardDef> LoadBoardDef(const std::filesystem::path& file, const TagFamilies& families) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  BoardDef d;
  TableReader grid = doc->root().Table("aprilgrid");
  AprilGridDef& g = d.aprilgrid;
  g.family = grid.String("family");
  g.rows = grid.Integer("rows", Between(2, 100));
  g.cols = grid.Integer("cols", Between(2, 100));
  g.tag_size_m = grid.Number("tag_size_m", Between(0.002, 1.0));
  g.spacing_m = grid.Number("spacing_m", Between(0.0, 1.0));
  g.spacing_where = grid.Where("spacing_m");
  g.first_id = grid.Integer("first_id", Between(0, 1e6));  // and within the family: below
  g.quad_decimate = grid.Number("quad_decimate", Between(1.0, 8.0));
  if (grid.ok()) {
    const auto family = families.find(g.family);
    if (family == families.end()) {
      grid.Error("family", fmt::format("unknown tag family '{}'", g.family));
    } else if (g.first_id + g.TagCount() > family->second) {
      grid.Error("first_id",
                 fmt::format("the board's ids {}-{} go beyond {}'s last id {}", g.first_id,
                             g.first_id + g.TagCount() - 1, g.family, family->second - 1));
    }
  }
  TableReader chess = doc->root().Table("chessboard");
  d.chessboard.inner_cols = chess.Integer("inner_cols", Between(3, 100));
  d.chessboard.inner_rows = chess.Integer("inner_rows", Between(3, 100));
  d.chessboard.square_m = chess.Number("square_m", Between(0.002, 1.0));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

}  // namespace kobito
