// Laying out tag sheets (tag_sheet.hpp). Sizes on paper are in metres like everything else; the
// printed text says millimetres because that is what a ruler shows.
#include "kobito/calibration/tag_sheet.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kobito/tracking/tag_pattern.hpp"

namespace kobito::calibration {
namespace {

constexpr double kMargin_m = 0.012;        // printers cannot print to the edge
constexpr double kTitleCap_m = 0.0035;     // cap height of the title line
constexpr double kTextCap_m = 0.0022;      // of every other line
constexpr double kLineStep = 1.9;          // baseline to baseline, in cap heights
constexpr double kTileGap_m = 0.008;       // between tiles
constexpr double kScaleBar_m = 0.1;        // the bar a technician checks the print with
constexpr double kCharWidthPerCap = 0.78;  // a generous average glyph width (Helvetica, Hershey)

double TextWidth(const std::string& text, double cap_m) {
  return double(text.size()) * cap_m * kCharWidthPerCap;
}

// Title, print instructions and the 100 mm scale bar; returns the y below them.
double AddHeader(Sheet& sheet, const std::string& title, const std::string& note) {
  double y = kMargin_m + kTitleCap_m;
  sheet.texts.push_back({{kMargin_m, y}, kTitleCap_m, title});
  y += kTextCap_m * kLineStep + kTitleCap_m * 0.4;
  sheet.texts.push_back({{kMargin_m, y}, kTextCap_m, note});
  y += kTextCap_m * kLineStep;
  sheet.texts.push_back(
      {{kMargin_m, y},
       kTextCap_m,
       "Print at 100% (actual size, no fit to page). Check with a ruler: this bar is 100 mm."});
  y += kTextCap_m;
  sheet.boxes.push_back({{kMargin_m, y}, {kScaleBar_m, 0.002}});
  return y + 0.002 + 0.008;
}

// The axis ("+x", "-z", ...) a unit vector points along most.
std::string AxisName(const glm::dvec3& v) {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(v[i]) > std::abs(v[axis])) axis = i;
  return fmt::format("{}{}", v[axis] < 0 ? '-' : '+', char('x' + axis));
}

glm::dvec2 Oriented(const PageSize& page, bool landscape) {
  return landscape ? glm::dvec2(page.size_m.y, page.size_m.x) : page.size_m;
}

}  // namespace

Result<PageSize> PageByName(std::string_view name) {
  if (name == "a4") return PageSize{"a4", {0.210, 0.297}};
  if (name == "a3") return PageSize{"a3", {0.297, 0.420}};
  if (name == "letter") return PageSize{"letter", {0.2159, 0.2794}};
  return Fail("page", fmt::format("unknown page size '{}' (expected a4, a3 or letter)", name));
}

Result<std::vector<Sheet>> LayoutTagSheets(const TagLayout& layout, double cut_m,
                                           const PageSize& page) {
  struct Tile {
    SheetTag tag;
    double side_m = 0;  // the square the tag (and its cut line) takes
    std::vector<std::string> lines;
    glm::dvec2 size_m;
  };
  std::vector<Tile> tiles;
  for (const TagPlacement& t : layout.tags) {
    auto pattern = tracking::MakeTagPattern(layout.family, t.id);
    if (!pattern) return std::unexpected(pattern.error());
    Tile tile;
    tile.tag = {t.id, {}, t.size_m};
    const double total_m = t.size_m * pattern->total_cells / pattern->black_cells;
    tile.side_m = std::max(total_m, cut_m);
    const glm::dvec3& p = t.T_object_tag.p;
    tile.lines = {
        fmt::format("{} tag {}: {:.1f} mm", layout.name, t.id, t.size_m * 1e3),
        fmt::format("faces {}, top edge to {}", AxisName(t.T_object_tag.q * glm::dvec3(0, 0, -1)),
                    AxisName(t.T_object_tag.q * glm::dvec3(0, -1, 0))),
        fmt::format("centre ({:.3f}, {:.3f}, {:.3f}) m", p.x, p.y, p.z)};
    double width = tile.side_m;
    for (const std::string& line : tile.lines) width = std::max(width, TextWidth(line, kTextCap_m));
    tile.size_m = {width, tile.side_m + kTextCap_m * (0.8 + kLineStep * double(tile.lines.size()))};
    tiles.push_back(std::move(tile));
  }

  const glm::dvec2 page_m = page.size_m;
  const std::string title = fmt::format("Kobito {} tags ({})", layout.name, layout.family);
  const std::string note =
      cut_m > 0 ? fmt::format(
                      "Cut along the grey squares ({:.1f} mm, one face each); stick each "
                      "tag centred on its face, top edge as labelled.",
                      cut_m * 1e3)
                : std::string("Stick each tag at its centre as labelled, top edge as labelled.");
  std::vector<Sheet> sheets;
  double x = 0, y = 0, row_height = 0, top = 0;
  auto new_page = [&] {
    Sheet& s = sheets.emplace_back();
    s.page_m = page_m;
    s.family = layout.family;
    top = AddHeader(s, title, note);
    x = kMargin_m, y = top, row_height = 0;
  };
  new_page();
  for (const Tile& tile : tiles) {
    if (tile.size_m.x > page_m.x - 2 * kMargin_m || tile.size_m.y > page_m.y - kMargin_m - top)
      return Fail(
          fmt::format("tag {}", tile.tag.id),
          fmt::format("{:.1f} mm does not fit on a {} page", tile.tag.size_m * 1e3, page.name));
    if (x + tile.size_m.x > page_m.x - kMargin_m)
      x = kMargin_m, y += row_height + kTileGap_m, row_height = 0;
    if (y + tile.size_m.y > page_m.y - kMargin_m) new_page();
    Sheet& s = sheets.back();
    const glm::dvec2 centre{x + tile.side_m / 2, y + tile.side_m / 2};
    SheetTag tag = tile.tag;
    tag.centre_m = centre;
    s.tags.push_back(tag);
    if (cut_m > 0) s.outlines.push_back({centre - cut_m / 2, {cut_m, cut_m}});
    double line_y = y + tile.side_m + kTextCap_m * 0.8;
    for (const std::string& line : tile.lines) {
      line_y += kTextCap_m * kLineStep;
      s.texts.push_back({{x, line_y}, kTextCap_m, line});
    }
    x += tile.size_m.x + kTileGap_m;
    row_height = std::max(row_height, tile.size_m.y);
  }
  if (sheets.size() > 1)  // the title is each page's first text
    for (size_t i = 0; i < sheets.size(); ++i)
      sheets[i].texts.front().text += fmt::format(", page {} of {}", i + 1, sheets.size());
  return sheets;
}

Result<Sheet> LayoutBoardSheet(const BoardDef& def, BoardKind kind, const PageSize& page) {
  glm::dvec2 pattern_m;    // the printed pattern's extent
  glm::dvec2 origin_in_m;  // the board frame's origin relative to the pattern's top-left
  if (kind == BoardKind::kAprilGrid) {
    const AprilGridDef& g = def.aprilgrid;
    // The last row's ids go below the board, in a gap's height.
    pattern_m = {g.cols * g.tag_size_m + (g.cols - 1) * g.spacing_m,
                 g.rows * (g.tag_size_m + g.spacing_m)};
    origin_in_m = {0, 0};
  } else {
    const ChessboardDef& c = def.chessboard;
    pattern_m = {(c.inner_cols + 1) * c.square_m, (c.inner_rows + 1) * c.square_m};
    origin_in_m = {c.square_m, c.square_m};
  }
  Sheet sheet;
  sheet.page_m = Oriented(page, pattern_m.x > pattern_m.y);
  sheet.family = def.aprilgrid.family;
  const std::string title = kind == BoardKind::kAprilGrid
                                ? "Kobito camera calibration board (AprilGrid)"
                                : "Kobito camera calibration board (chessboard)";
  const double top =
      AddHeader(sheet, title, DescribeBoard(def, kind) + ". Glue flat onto something rigid.");
  const glm::dvec2 room{sheet.page_m.x - 2 * kMargin_m, sheet.page_m.y - kMargin_m - top};
  if (pattern_m.x > room.x || pattern_m.y > room.y)
    return Fail(
        std::string(BoardName(kind)),
        fmt::format("the board is {:.0f} x {:.0f} mm but a {} page has room for {:.0f} x "
                    "{:.0f} mm: use a larger page or a smaller board in board.toml",
                    pattern_m.x * 1e3, pattern_m.y * 1e3, page.name, room.x * 1e3, room.y * 1e3));
  const glm::dvec2 corner{(sheet.page_m.x - pattern_m.x) / 2, top + (room.y - pattern_m.y) / 2};
  sheet.board_origin_m = corner + origin_in_m;

  if (kind == BoardKind::kAprilGrid) {
    const AprilGridDef& g = def.aprilgrid;
    auto pattern = tracking::MakeTagPattern(g.family, g.first_id);
    if (!pattern) return std::unexpected(pattern.error());
    // The id goes in the gap below its tag, between the white borders.
    const double border_m =
        g.tag_size_m * (pattern->total_cells - pattern->black_cells) / (2.0 * pattern->black_cells);
    const double id_cap_m = std::min(kTextCap_m, (g.spacing_m - 2 * border_m) * 0.45);
    for (int row = 0; row < g.rows; ++row)
      for (int col = 0; col < g.cols; ++col) {
        const int id = g.first_id + row * g.cols + col;
        const glm::dvec2 centre = corner + g.TagCentre(row, col);
        sheet.tags.push_back({id, centre, g.tag_size_m});
        // Too small to read is left out: the header names the ids.
        if (id_cap_m < 0.0008) continue;
        const std::string text = std::to_string(id);
        sheet.texts.push_back({{centre.x - TextWidth(text, id_cap_m) / 2,
                                centre.y + g.tag_size_m / 2 + g.spacing_m / 2 + id_cap_m / 2},
                               id_cap_m,
                               text});
      }
  } else {
    const ChessboardDef& c = def.chessboard;
    for (int row = 0; row <= c.inner_rows; ++row)
      for (int col = 0; col <= c.inner_cols; ++col)
        if ((row + col) % 2 == 0)
          sheet.boxes.push_back(
              {corner + glm::dvec2(col, row) * c.square_m, {c.square_m, c.square_m}});
  }
  return sheet;
}

}  // namespace kobito::calibration
