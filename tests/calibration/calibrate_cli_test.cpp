// `kobito tags print` and `kobito calibrate camera` as a technician runs them: sheets and their
// layout files, a calibration from the synthetic board camera and from a folder of images, and
// bad input (too few views, no board, no such source) answered with what to do next, exit code
// 2 and no file written.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "../run_kobito.hpp"
#include "fixture.hpp"
#include "kobito/calibration/image_file.hpp"
#include "kobito/calibration/synthetic_board.hpp"

namespace kobito::calibration {
namespace {

using test_support::Output;
using test_support::RunKobito;

std::filesystem::path TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("kobito_calibrate_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(TagsCli, PrintsSheetsWithTheLayoutTheyWerePrintedFrom) {
  const auto dir = TempDir("tags");
  Output can = RunKobito("tags print --what can --dpi 72 --out " + dir.string());
  ASSERT_EQ(can.exit_code, 0) << can.text;
  EXPECT_TRUE(Has(can.text, "5 tags of the can layout on 2 a4 pages; PNG at 72 dpi")) << can.text;
  for (const char* f : {"can_tags.pdf", "can_tags_1.png", "can_tags_2.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_EQ(Read(dir / "can_tags.toml"), Read(DefaultDataDir() / "tracking/can_tags.toml"));

  Output board = RunKobito("tags print --what board --dpi 72 --out " + dir.string());
  ASSERT_EQ(board.exit_code, 0) << board.text;
  EXPECT_TRUE(Has(board.text, "aprilgrid 5x7 tag36h11 ids 100-134")) << board.text;
  EXPECT_EQ(Read(dir / "board.toml"), Read(DefaultDataDir() / "calibration/board.toml"));
  auto png = ReadGrayImage(dir / "aprilgrid.png");
  ASSERT_TRUE(png) << png.error().message();
  EXPECT_EQ(png->width, 842);  // A4 landscape at 72 dpi
  EXPECT_EQ(png->height, 595);
  EXPECT_TRUE(Read(dir / "aprilgrid.pdf").starts_with("%PDF-1.4"));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".partial") << entry.path();

  Output bad = RunKobito("tags print --what mug --out " + dir.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(Has(bad.text, "--what: mug not in {can,table,board,chessboard}")) << bad.text;
  std::filesystem::remove_all(dir);
}

// The calibration file `out` holds, checked against the synthetic camera.
void ExpectCloseToTheSyntheticCamera(const std::filesystem::path& out) {
  const DefaultData d = LoadDefaultData();
  auto camera = tracking::LoadCameraModel(out);
  ASSERT_TRUE(camera) << camera.error().message();
  const CameraModel& t = d.synthetic_camera;
  EXPECT_EQ(camera->width_px, t.width_px);
  EXPECT_NEAR(camera->fx_px, t.fx_px, 0.005 * t.fx_px);
  EXPECT_NEAR(camera->fy_px, t.fy_px, 0.005 * t.fy_px);
  EXPECT_NEAR(camera->cx_px, t.cx_px, 0.005 * t.cx_px);
  EXPECT_NEAR(camera->cy_px, t.cy_px, 0.005 * t.cy_px);
}

TEST(CalibrateCli, SyntheticBoardCameraCapturesGuidedViewsAndWritesTheYaml) {
  const auto dir = TempDir("synthetic");
  for (const char* board : {"aprilgrid", "chessboard"}) {
    const auto out = dir / (std::string(board) + ".yaml");
    Output r = RunKobito(
        fmt::format("calibrate camera --source synthetic --synthetic-poses 10 --board {} --out {}",
                    board, out.string()));
    ASSERT_EQ(r.exit_code, 0) << r.text;
    EXPECT_TRUE(Has(r.text, "frame 1: captured view 1 (")) << r.text;
    EXPECT_TRUE(Has(r.text, "still needed: image regions: ")) << r.text;
    EXPECT_TRUE(Has(r.text, "RMS reprojection error 0.")) << r.text;
    EXPECT_TRUE(Has(r.text, "synthetic truth: fx ")) << r.text;
    ExpectCloseToTheSyntheticCamera(out);
  }
  std::filesystem::remove_all(dir);
}

// `count` rendered views of the board as PNG files view_<first + i>.png in `dir`.
void WriteViews(const std::filesystem::path& dir, int first, int count,
                BoardKind kind = BoardKind::kAprilGrid) {
  const DefaultData d = LoadDefaultData();
  auto renderer = BoardRenderer::Create(d.board, kind, d.synthetic_camera, d.def.synthetic.look);
  ASSERT_TRUE(renderer);
  const auto poses = ScriptedBoardPoses(d.synthetic_camera, d.board, kind, first + count, 21);
  for (int i = first; i < first + count; ++i) {
    auto png = EncodePng(renderer->Render(poses[size_t(i)], std::uint64_t(i)));
    ASSERT_TRUE(png);
    std::ofstream(dir / fmt::format("view_{:02}.png", i), std::ios::binary)
        .write(reinterpret_cast<const char*>(png->data()), std::streamsize(png->size()));
  }
}

TEST(CalibrateCli, FolderOfImagesTooFewViewsSaysWhatToCaptureThenCalibrates) {
  const auto dir = TempDir("folder");
  const auto out = dir / "camera.yaml";
  WriteViews(dir, 0, 3);
  const std::string args =
      fmt::format("calibrate camera --source {} --out {}", dir.string(), out.string());
  Output few = RunKobito(args);
  EXPECT_EQ(few.exit_code, 2) << few.text;
  EXPECT_TRUE(Has(few.text,
                  "kobito calibrate camera: calibration: 3 usable views of the board, 8 needed: "
                  "capture 5 more. Capture next: image regions: "))
      << few.text;
  EXPECT_TRUE(Has(few.text, "tilts: ")) << few.text;
  EXPECT_TRUE(Has(few.text, "; no calibration written")) << few.text;
  EXPECT_FALSE(std::filesystem::exists(out));

  WriteViews(dir, 3, 7);
  Output ok = RunKobito(args);
  ASSERT_EQ(ok.exit_code, 0) << ok.text;
  EXPECT_TRUE(Has(ok.text, "view_07.png: ")) << ok.text;
  EXPECT_TRUE(Has(ok.text, "calibrated from 10 views")) << ok.text;
  ExpectCloseToTheSyntheticCamera(out);
  EXPECT_FALSE(std::filesystem::exists(dir / "camera.yaml.partial"));
  std::filesystem::remove_all(dir);
}

// The default board file with `from` replaced by `to` (one field of the print got wrong), in `dir`.
std::filesystem::path EditedBoardFile(
    const std::filesystem::path& dir, const std::string& name,
    const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = Read(DefaultDataDir() / "calibration/board.toml");
  for (const auto& [from, to] : edits) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const auto file = dir / name;
  std::ofstream(file) << text;
  return file;
}

TEST(CalibrateCli, ABoardFileThatDoesNotMatchTheImagesIsRefusedWithWhatToCheck) {
  const auto dir = TempDir("mismatch");
  const auto images = dir / "images";
  std::filesystem::create_directories(images);
  WriteViews(images, 0, 10);  // the default 5x7 board
  const auto out = dir / "camera.yaml";
  auto run = [&](const std::filesystem::path& board) {
    return RunKobito(fmt::format("calibrate camera --source {} --board-file {} --out {}",
                                 images.string(), board.string(), out.string()));
  };
  // A 4x6 board file for the 5x7 board: its ids 100-123 are all on the print, in other places.
  Output small = run(
      EditedBoardFile(dir, "board_4x6.toml", {{"rows = 5", "rows = 4"}, {"cols = 7", "cols = 6"}}));
  EXPECT_EQ(small.exit_code, 2) << small.text;
  EXPECT_TRUE(Has(small.text, "image 1/10 view_00.png: ")) << small.text;
  EXPECT_TRUE(Has(small.text, "image 10/10 view_09.png: ")) << small.text;
  EXPECT_TRUE(Has(small.text, "kobito calibrate camera: " + (dir / "board_4x6.toml").string() +
                                  ": the board in the images does not fit it: the best fit over "
                                  "10 views leaves "))
      << small.text;
  EXPECT_TRUE(Has(small.text,
                  " px RMS reprojection error (limit 1.5 px). Check its rows, cols, "
                  "first_id, tag_size_m and spacing_m against the print"))
      << small.text;
  EXPECT_TRUE(Has(small.text, "; no calibration written")) << small.text;
  EXPECT_FALSE(Has(small.text, "wrote ")) << small.text;
  EXPECT_FALSE(std::filesystem::exists(out));

  // A board file with other ids: the tags are seen, and said to be.
  Output ids = run(EditedBoardFile(dir, "board_200.toml", {{"first_id = 100", "first_id = 200"}}));
  EXPECT_EQ(ids.exit_code, 2) << ids.text;
  EXPECT_TRUE(Has(ids.text, "none of the board's ids (board ids 200-234, seen 100-134)"))
      << ids.text;
  EXPECT_TRUE(Has(ids.text,
                  "kobito calibrate camera: the board (aprilgrid 5x7 tag36h11 ids "
                  "200-234, tags 21.0 mm, gaps 10.5 mm) was not found in any of the 10 "
                  "images: "))
      << ids.text;
  EXPECT_TRUE(Has(ids.text, "Check first_id, rows and cols in the board file against the print"))
      << ids.text;
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

TEST(CalibrateCli, AChessboardWithAnotherCornerCountIsReportedImageByImage) {
  const auto dir = TempDir("chess");
  const auto images = dir / "images";
  std::filesystem::create_directories(images);
  WriteViews(images, 0, 3, BoardKind::kChessboard);  // 9x6 inner corners
  const auto out = dir / "camera.yaml";
  const auto board = EditedBoardFile(dir, "board_8x6.toml", {{"inner_cols = 9", "inner_cols = 8"}});
  const auto start = std::chrono::steady_clock::now();
  Output r =
      RunKobito(fmt::format("calibrate camera --source {} --board chessboard --board-file "
                            "{} --out {}",
                            images.string(), board.string(), out.string()));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 2) << r.text;
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(Has(r.text, fmt::format("image {}/3 view_{:02}.png: no board found", i + 1, i)))
        << r.text;
  EXPECT_TRUE(Has(r.text,
                  "the board (chessboard 8x6 inner corners, squares 22.0 mm) was not "
                  "found in any of the 3 images"))
      << r.text;
  EXPECT_FALSE(std::filesystem::exists(out));
  std::printf("3 images with the wrong corner count: %.2f s\n", seconds);
  std::filesystem::remove_all(dir);
}

TEST(CalibrateCli, ABoardNeverFoundOrNoSourceIsBadInputAndWritesNothing) {
  const auto dir = TempDir("empty");
  tracking::GrayImage blank{320, 240, std::vector<std::uint8_t>(320 * 240, 128)};
  for (const char* name : {"a.png", "b.png"}) {
    auto png = EncodePng(blank);
    std::ofstream(dir / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(png->data()), std::streamsize(png->size()));
  }
  const auto out = dir / "camera.yaml";
  Output none =
      RunKobito(fmt::format("calibrate camera --source {} --out {}", dir.string(), out.string()));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_TRUE(Has(none.text,
                  "kobito calibrate camera: the board (aprilgrid 5x7 tag36h11 ids 100-134, tags "
                  "21.0 mm, gaps 10.5 mm) was not found in any of the 2 images: show the printed "
                  "board whole, flat, well lit and in focus"))
      << none.text;
  EXPECT_FALSE(std::filesystem::exists(out));

  Output missing =
      RunKobito("calibrate camera --source " + (dir / "nope").string() + " --out " + out.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(Has(missing.text,
                  "is not a folder of images, a camera (/dev/videoN) or "
                  "'synthetic'"))
      << missing.text;
  if (!std::filesystem::exists("/dev/video9")) {
    Output camera = RunKobito("calibrate camera --source /dev/video9 --out " + out.string());
    EXPECT_EQ(camera.exit_code, 1);
    EXPECT_TRUE(Has(camera.text, "/dev/video9: cannot open the camera")) << camera.text;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kobito::calibration
