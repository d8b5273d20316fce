// Tag sheets to pixels and to a vector PDF. The PDF is written by hand: a handful of
// objects (catalog, pages, one font, a content stream per page) with filled rectangles for the
// tags' black cells, so its sizes are exact whatever the printer's resolution.
#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "kobito/calibration/tag_sheet.hpp"
#include "kobito/tracking/cv_util.hpp"
#include "kobito/tracking/tag_pattern.hpp"

namespace kobito::calibration {
namespace {

constexpr double kInch_m = 0.0254;
constexpr double kTextGrey = 0.25;    // of 1 (black 0): text reads clearly but is not a tag
constexpr double kOutlineGrey = 0.6;  // cut lines: visible, and too light for the detector
constexpr double kOutlineWidth_m = 0.0002;

const tracking::TagPattern& PatternOf(std::map<int, tracking::TagPattern>& cache,
                                      const std::string& family, int id) {
  auto it = cache.find(id);
  if (it == cache.end()) {
    auto pattern = tracking::MakeTagPattern(family, id);
    assert(pattern && "sheets are laid out from valid ids of their family");
    it = cache.emplace(id, std::move(*pattern)).first;
  }
  return it->second;
}

// PDF string literal: ASCII with ( ) \ escaped.
std::string PdfString(std::string_view text) {
  std::string out = "(";
  for (char c : text) {
    if (c == '(' || c == ')' || c == '\\') out += '\\';
    out += (c >= 32 && c < 127) ? c : '?';
  }
  return out + ")";
}

}  // namespace

tracking::GrayImage RenderSheet(const Sheet& sheet, double dpi) {
  const double px_per_m = dpi / kInch_m;
  tracking::GrayImage out;
  out.width = int(std::lround(sheet.page_m.x * px_per_m));
  out.height = int(std::lround(sheet.page_m.y * px_per_m));
  out.pixels.assign(size_t(out.width) * out.height, 255);
  cv::Mat page = tracking::View(out);
  // Pixel edges: pixel j covers [j, j + 1) in these coordinates.
  auto edge = [&](double m) { return int(std::lround(m * px_per_m)); };
  auto fill = [&](int x0, int y0, int x1, int y1, double grey) {
    const cv::Rect r = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, out.width, out.height);
    if (!r.empty()) page(r).setTo(cv::Scalar(255 * grey));
  };
  for (const SheetBox& b : sheet.boxes)
    fill(edge(b.min_m.x), edge(b.min_m.y), edge(b.min_m.x + b.size_m.x),
         edge(b.min_m.y + b.size_m.y), 0);
  const int line_px = std::max(1, int(std::lround(kOutlineWidth_m * px_per_m)));
  for (const SheetOutline& o : sheet.outlines) {
    const int x0 = edge(o.min_m.x), y0 = edge(o.min_m.y);
    const int x1 = edge(o.min_m.x + o.size_m.x), y1 = edge(o.min_m.y + o.size_m.y);
    fill(x0, y0, x1, y0 + line_px, kOutlineGrey);
    fill(x0, y1 - line_px, x1, y1, kOutlineGrey);
    fill(x0, y0, x0 + line_px, y1, kOutlineGrey);
    fill(x1 - line_px, y0, x1, y1, kOutlineGrey);
  }
  std::map<int, tracking::TagPattern> patterns;
  for (const SheetTag& t : sheet.tags) {
    const tracking::TagPattern& p = PatternOf(patterns, sheet.family, t.id);
    const double cell_m = t.size_m / p.black_cells;
    const double left_m = t.centre_m.x - cell_m * p.total_cells / 2;
    const double top_m = t.centre_m.y - cell_m * p.total_cells / 2;
    for (int row = 0; row < p.total_cells; ++row)
      for (int col = 0; col < p.total_cells; ++col)
        if (!p.is_white(col, row))
          fill(edge(left_m + col * cell_m), edge(top_m + row * cell_m),
               edge(left_m + (col + 1) * cell_m), edge(top_m + (row + 1) * cell_m), 0);
  }
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  int baseline = 0;
  const double cap_px_at_1 = cv::getTextSize("H", font, 1.0, 1, &baseline).height;
  for (const SheetText& t : sheet.texts) {
    const double cap_px = t.cap_height_m * px_per_m;
    const int thickness = std::max(1, int(std::lround(cap_px / 9)));
    cv::putText(page, t.text, cv::Point(edge(t.baseline_m.x), edge(t.baseline_m.y)), font,
                cap_px / cap_px_at_1, cv::Scalar(255 * kTextGrey), thickness, cv::LINE_AA);
  }
  return out;
}

std::string SheetsPdf(const std::vector<Sheet>& sheets, std::string_view title) {
  constexpr double kPt_per_m = 72.0 / kInch_m;
  std::vector<std::string> objects;  // object i + 1
  const int n = int(sheets.size());
  // 1 catalog, 2 pages, 3 font, 4 info, then page and content pairs.
  std::string kids;
  for (int i = 0; i < n; ++i) kids += fmt::format("{} 0 R ", 5 + 2 * i);
  objects.push_back("<< /Type /Catalog /Pages 2 0 R >>");
  objects.push_back(fmt::format("<< /Type /Pages /Kids [{}] /Count {} >>", kids, n));
  objects.push_back("<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>");
  objects.push_back(fmt::format("<< /Title {} /Producer (kobito tags print) >>", PdfString(title)));
  for (int i = 0; i < n; ++i) {
    const Sheet& s = sheets[size_t(i)];
    std::map<int, tracking::TagPattern> patterns;
    const double page_h = s.page_m.y * kPt_per_m;
    // A rectangle in page metres (y down) as PDF points (y up).
    auto rect = [&](glm::dvec2 min_m, glm::dvec2 size_m) {
      return fmt::format("{:.3f} {:.3f} {:.3f} {:.3f} re\n", min_m.x * kPt_per_m,
                         page_h - (min_m.y + size_m.y) * kPt_per_m, size_m.x * kPt_per_m,
                         size_m.y * kPt_per_m);
    };
    std::string content = "0 g\n";
    for (const SheetBox& b : s.boxes) content += rect(b.min_m, b.size_m);
    if (!s.boxes.empty()) content += "f\n";
    for (const SheetTag& t : s.tags) {
      const tracking::TagPattern& p = PatternOf(patterns, s.family, t.id);
      const double cell_m = t.size_m / p.black_cells;
      const glm::dvec2 top_left = t.centre_m - cell_m * p.total_cells / 2;
      content += fmt::format("% tag {}\nq\n", t.id);
      for (int row = 0; row < p.total_cells; ++row)
        for (int col = 0; col < p.total_cells;) {  // runs of black cells, one rectangle each
          if (p.is_white(col, row)) {
            ++col;
            continue;
          }
          int end = col;
          while (end < p.total_cells && !p.is_white(end, row)) ++end;
          content +=
              rect(top_left + glm::dvec2(col, row) * cell_m, glm::dvec2(end - col, 1) * cell_m);
          col = end;
        }
      content += "f\nQ\n";
    }
    if (!s.outlines.empty()) {
      content += fmt::format("{} G {:.3f} w\n", kOutlineGrey, kOutlineWidth_m * kPt_per_m);
      for (const SheetOutline& o : s.outlines) content += rect(o.min_m, o.size_m) + "S\n";
    }
    content += fmt::format("{} g\n", kTextGrey);
    for (const SheetText& t : s.texts)
      // Helvetica's capitals are 0.718 of its size.
      content += fmt::format("BT /F1 {:.3f} Tf {:.3f} {:.3f} Td {} Tj ET\n",
                             t.cap_height_m * kPt_per_m / 0.718, t.baseline_m.x * kPt_per_m,
                             page_h - t.baseline_m.y * kPt_per_m, PdfString(t.text));
    objects.push_back(fmt::format(
        "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {:.3f} {:.3f}] /Resources << /Font << /F1 "
        "3 0 R >> >> /Contents {} 0 R >>",
        s.page_m.x * kPt_per_m, page_h, 6 + 2 * i));
    objects.push_back(
        fmt::format("<< /Length {} >>\nstream\n{}endstream", content.size(), content));
  }
  std::string pdf = "%PDF-1.4\n%\xE2\xE3\xCF\xD3\n";
  std::vector<size_t> offsets;
  for (size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += fmt::format("{} 0 obj\n{}\nendobj\n", i + 1, objects[i]);
  }
  const size_t xref = pdf.size();
  pdf += fmt::format("xref\n0 {}\n0000000000 65535 f \n", objects.size() + 1);
  for (size_t off : offsets) pdf += fmt::format("{:010d} 00000 n \n", off);
  pdf += fmt::format("trailer\n<< /Size {} /Root 1 0 R /Info 4 0 R >>\nstartxref\n{}\n%%EOF\n",
                     objects.size() + 1, xref);
  return pdf;
}

}  // namespace kobito::calibration
