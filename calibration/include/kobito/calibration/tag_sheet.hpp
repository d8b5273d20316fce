// Printable sheets of tags: the can's faces, the table's tags and the calibration boards, laid
// out on pages, rasterised to PNG at a given resolution or written as a vector PDF whose sizes
// are exact when printed at 100% (image_file.hpp writes the PNGs).
//
// Page coordinates: metres from the top-left corner of the page, x right, y down.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/calibration/board.hpp"
#include "kobito/config/error.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

struct PageSize {
  std::string name;   // "a4", "a3", "letter"
  glm::dvec2 size_m;  // portrait: width < height
};

// "a4", "a3" or "letter"; anything else is an error listing them.
Result<PageSize> PageByName(std::string_view name);

struct SheetTag {
  int id = 0;
  glm::dvec2 centre_m;  // page coordinates; the tag prints upright (its x right, y down the page)
  double size_m = 0;    // edge of the black square
};
struct SheetBox {  // filled black
  glm::dvec2 min_m, size_m;
};
struct SheetOutline {  // a thin grey line to cut along
  glm::dvec2 min_m, size_m;
};
struct SheetText {
  glm::dvec2 baseline_m;  // left end of the baseline
  double cap_height_m = 0;
  std::string text;  // ASCII
};

struct Sheet {
  glm::dvec2 page_m;  // width, height (landscape when wider)
  std::string family;
  std::vector<SheetTag> tags;
  std::vector<SheetBox> boxes;
  std::vector<SheetOutline> outlines;
  std::vector<SheetText> texts;
  // For a board sheet: the page position of the board frame's origin (board x, y run along the
  // page's x, y).
  std::optional<glm::dvec2> board_origin_m;
};

// One tile per tag of `layout`, labelled with its id, size, place on the object and which way its
// top edge points; `cut_m` > 0 draws a square of that side around each tag to cut along (the can's
// faces). As many pages as needed.
Result<std::vector<Sheet>> LayoutTagSheets(const TagLayout& layout, double cut_m,
                                           const PageSize& page);
// The board on one page (landscape if wider than tall), each tag's id beside it; an error if it
// does not fit.
Result<Sheet> LayoutBoardSheet(const BoardDef& def, BoardKind kind, const PageSize& page);

// The sheet at `dpi` dots per inch: white paper, black tags and boxes, grey cut lines and text.
// Cell edges fall on whole pixels, so each tag's black square is its size at `dpi` within 1 px.
tracking::GrayImage RenderSheet(const Sheet& sheet, double dpi);
// A PDF with one page per sheet: tags and boxes as filled rectangles, text in Helvetica.
std::string SheetsPdf(const std::vector<Sheet>& sheets, std::string_view title);

}  // namespace kobito::calibration
