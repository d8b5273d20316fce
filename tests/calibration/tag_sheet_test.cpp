// Printed sheets: the PNGs decode back to the right ids at the right size in pixels, and the PDF
// gives each tag its true size in points.
#include "kobito/calibration/tag_sheet.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>

#include "kobito/calibration/image_file.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/detector.hpp"

namespace kobito::calibration {
namespace {

constexpr double kDpi = 150;

TagLayout Layout(const char* file) {
  auto layout = tracking::LoadTagLayout(DefaultDataDir() / "tracking" / file);
  EXPECT_TRUE(layout) << layout.error().message();
  return *layout;
}

BoardDef Board() {
  auto def = LoadBoard(DefaultBoardFile());
  EXPECT_TRUE(def) << def.error().message();
  return *def;
}

PageSize A4() { return *PageByName("a4"); }

// Decodes the PNG bytes as a viewer would and finds the tags in them.
std::vector<tracking::TagDetection> DetectInPng(const std::vector<std::uint8_t>& png) {
  cv::Mat decoded = cv::imdecode(png, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(decoded.empty());
  tracking::GrayImage image;
  image.width = decoded.cols;
  image.height = decoded.rows;
  image.pixels.assign(decoded.data, decoded.data + decoded.total());
  // The installation's detector (tag36h11), on the full image.
  DetectorSettings settings =
      LoadTrackingDef(DefaultTrackingFile(), tracking::KnownTagFamilies()).value().detector;
  settings.quad_decimate = 1.0;
  return tracking::TagDetector::Create(settings)->Detect(image);
}

// Every tag of the sheets is found once with its black square's edge within 1 px of its size.
void ExpectSheetsDecode(const std::vector<Sheet>& sheets) {
  for (const Sheet& sheet : sheets) {
    auto png = EncodePng(RenderSheet(sheet, kDpi), kDpi);
    ASSERT_TRUE(png) << png.error().message();
    const auto found = DetectInPng(*png);
    std::set<int> expected, seen;
    for (const SheetTag& t : sheet.tags) expected.insert(t.id);
    for (const tracking::TagDetection& d : found) {
      seen.insert(d.id);
      auto tag = std::ranges::find(sheet.tags, d.id, &SheetTag::id);
      ASSERT_NE(tag, sheet.tags.end()) << "unexpected id " << d.id;
      const double size_px = tag->size_m / 0.0254 * kDpi;
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(glm::length(d.corners_px[k] - d.corners_px[(k + 1) % 4]), size_px, 1.0)
            << "tag " << d.id << " side " << k;
      const glm::dvec2 centre =
          (d.corners_px[0] + d.corners_px[1] + d.corners_px[2] + d.corners_px[3]) / 4.0;
      EXPECT_NEAR(centre.x, tag->centre_m.x / 0.0254 * kDpi - 0.5, 1.0) << "tag " << d.id;
      EXPECT_NEAR(centre.y, tag->centre_m.y / 0.0254 * kDpi - 0.5, 1.0) << "tag " << d.id;
    }
    EXPECT_EQ(seen, expected);
    EXPECT_EQ(found.size(), sheet.tags.size());
  }
}

TEST(TagSheet, CanFacesDecodeAtTheirSizeWithCutLines) {
  auto sheets = LayoutTagSheets(Layout("can_tags.toml"), 0.08, A4());
  ASSERT_TRUE(sheets) << sheets.error().message();
  std::vector<SheetText> texts;
  size_t tags = 0, outlines = 0;
  for (const Sheet& s : *sheets) {
    tags += s.tags.size();
    outlines += s.outlines.size();
    texts.insert(texts.end(), s.texts.begin(), s.texts.end());
  }
  EXPECT_EQ(tags, 5u);
  EXPECT_EQ(outlines, 5u);
  ExpectSheetsDecode(*sheets);
  EXPECT_TRUE(std::ranges::any_of(
      texts, [](const SheetText& t) { return t.text == "can tag 1: 60.0 mm"; }));
  EXPECT_TRUE(std::ranges::any_of(
      texts, [](const SheetText& t) { return t.text == "faces +z, top edge to +y"; }));
}

TEST(TagSheet, TableTagsFlowOntoPagesAndDecode) {
  auto sheets = LayoutTagSheets(Layout("table_tags.toml"), 0, A4());
  ASSERT_TRUE(sheets) << sheets.error().message();
  size_t tags = 0;
  for (const Sheet& s : *sheets) tags += s.tags.size();
  EXPECT_EQ(tags, 8u);
  EXPECT_GE(sheets->size(), 2u);
  ExpectSheetsDecode(*sheets);
}

TEST(TagSheet, AprilGridDecodesEveryIdAndKeepsItsGeometry) {
  const BoardDef def = Board();
  auto sheet = LayoutBoardSheet(def, BoardKind::kAprilGrid, A4());
  ASSERT_TRUE(sheet) << sheet.error().message();
  EXPECT_GT(sheet->page_m.x, sheet->page_m.y);  // landscape
  ASSERT_EQ(int(sheet->tags.size()), def.aprilgrid.TagCount());
  ExpectSheetsDecode({*sheet});
  // The board frame's points are where the tags' corners are printed.
  const auto points = BoardPoints(def, BoardKind::kAprilGrid);
  const glm::dvec2 first_corner = *sheet->board_origin_m + glm::dvec2(points[3]);  // top-left
  const SheetTag& first = sheet->tags[0];
  EXPECT_EQ(first.id, def.aprilgrid.first_id);
  EXPECT_NEAR(first_corner.x, first.centre_m.x - first.size_m / 2, 1e-12);
  EXPECT_NEAR(first_corner.y, first.centre_m.y - first.size_m / 2, 1e-12);
}

TEST(TagSheet, PngCarriesItsResolution) {
  auto sheet = LayoutBoardSheet(Board(), BoardKind::kChessboard, A4());
  ASSERT_TRUE(sheet) << sheet.error().message();
  auto png = EncodePng(RenderSheet(*sheet, 300), 300);
  ASSERT_TRUE(png);
  const std::string bytes(png->begin(), png->end());
  const size_t at = bytes.find("pHYs");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(at, 8u + 25u + 4u);  // right after IHDR
  auto be32 = [&](size_t i) {
    return std::uint32_t(std::uint8_t(bytes[i])) << 24 |
           std::uint32_t(std::uint8_t(bytes[i + 1])) << 16 |
           std::uint32_t(std::uint8_t(bytes[i + 2])) << 8 | std::uint8_t(bytes[i + 3]);
  };
  EXPECT_EQ(be32(at + 4), 11811u);  // 300 dots per inch in dots per metre
  EXPECT_EQ(be32(at + 8), 11811u);
  cv::Mat decoded = cv::imdecode(*png, cv::IMREAD_GRAYSCALE);  // still a valid PNG
  EXPECT_EQ(decoded.cols, 3508);
  EXPECT_EQ(decoded.rows, 2480);
}

// The bounding box, in points, of the rectangles the PDF draws for tag `id`.
cv::Rect2d PdfTagBox(const std::string& pdf, int id) {
  const std::string start = "% tag " + std::to_string(id) + "\nq\n";
  const size_t from = pdf.find(start);
  EXPECT_NE(from, std::string::npos) << "tag " << id;
  const size_t to = pdf.find("f\nQ\n", from);
  const std::string body = pdf.substr(from + start.size(), to - from - start.size());
  const std::regex re(R"(([-\d.]+) ([-\d.]+) ([-\d.]+) ([-\d.]+) re)");
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (auto it = std::sregex_iterator(body.begin(), body.end(), re); it != std::sregex_iterator();
       ++it) {
    const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
    const double w = std::stod((*it)[3]), h = std::stod((*it)[4]);
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x + w), y1 = std::max(y1, y + h);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

TEST(TagSheet, PdfGivesTheTrueSizeWhenPrintedAtActualSize) {
  auto can = LayoutTagSheets(Layout("can_tags.toml"), 0.08, A4());
  auto board = LayoutBoardSheet(Board(), BoardKind::kAprilGrid, A4());
  ASSERT_TRUE(can && board);
  std::vector<Sheet> sheets = *can;
  sheets.push_back(*board);
  const std::string pdf = SheetsPdf(sheets, "test");
  EXPECT_TRUE(pdf.starts_with("%PDF-1.4\n"));
  EXPECT_TRUE(pdf.ends_with("%%EOF\n"));
  EXPECT_NE(pdf.find("/MediaBox [0 0 595.276 841.890]"), std::string::npos);  // A4 portrait
  EXPECT_NE(pdf.find("/MediaBox [0 0 841.890 595.276]"), std::string::npos);  // and landscape
  const int pages = int(sheets.size());
  EXPECT_NE(pdf.find(fmt::format("/Count {}", pages)), std::string::npos);
  // 60 mm and 21 mm black squares in points (1/72 inch).
  const cv::Rect2d can_tag = PdfTagBox(pdf, 1);
  EXPECT_NEAR(can_tag.width, 60 / 25.4 * 72, 0.01);
  EXPECT_NEAR(can_tag.height, 60 / 25.4 * 72, 0.01);
  const cv::Rect2d board_tag = PdfTagBox(pdf, 117);
  EXPECT_NEAR(board_tag.width, 21 / 25.4 * 72, 0.01);
  EXPECT_NEAR(board_tag.height, 21 / 25.4 * 72, 0.01);
  // The cross-reference table points at each object.
  const std::regex xref_entry(R"((\d{10}) 00000 n \n)");
  int objects = 0;
  for (auto it = std::sregex_iterator(pdf.begin(), pdf.end(), xref_entry);
       it != std::sregex_iterator(); ++it) {
    ++objects;
    const size_t offset = std::stoul((*it)[1]);
    EXPECT_EQ(pdf.substr(offset, std::to_string(objects).size() + 6),
              std::to_string(objects) + " 0 obj");
  }
  EXPECT_EQ(objects, 4 + 2 * pages);
}

TEST(TagSheet, ABoardTooLargeForThePageAndUnknownPagesAreErrors) {
  BoardDef def = Board();
  def.aprilgrid.tag_size_m = 0.05;
  auto sheet = LayoutBoardSheet(def, BoardKind::kAprilGrid, A4());
  ASSERT_FALSE(sheet);
  EXPECT_NE(sheet.error().message().find("use a larger page or a smaller board in board.toml"),
            std::string::npos)
      << sheet.error().message();
  EXPECT_EQ(PageByName("a5").error().message(),
            "page: unknown page size 'a5' (expected a4, a3 or letter)");
}

}  // namespace
}  // namespace kobito::calibration
