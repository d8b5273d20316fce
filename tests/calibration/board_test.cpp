// The boards: the default's ids stay clear of the can's and the table's, gaps too narrow for the
// family's white borders name file, line and field (the file's other fields:
// tests/config/board_def_test.cpp), detection in bounded time.
#include "kobito/calibration/board.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <ctime>
#include <fstream>

#include "fixture.hpp"
#include "kobito/calibration/synthetic_board.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {
namespace {

TEST(Board, DefaultBoardIdsAreClearOfTheCanAndTheTable) {
  auto def = LoadBoard(DefaultBoardFile());
  ASSERT_TRUE(def) << def.error().message();
  const AprilGridDef& g = def->aprilgrid;
  EXPECT_EQ(BoardPoints(*def, BoardKind::kAprilGrid).size(), size_t(4 * g.TagCount()));
  EXPECT_EQ(BoardPoints(*def, BoardKind::kChessboard).size(),
            size_t(def->chessboard.inner_cols * def->chessboard.inner_rows));
  for (const char* file : {"can_tags.toml", "table_tags.toml"}) {
    auto layout = tracking::LoadTagLayout(DefaultDataDir() / "tracking" / file);
    ASSERT_TRUE(layout) << layout.error().message();
    EXPECT_EQ(layout->family, g.family);
    for (const TagPlacement& t : layout->tags)
      EXPECT_FALSE(t.id >= g.first_id && t.id < g.first_id + g.TagCount())
          << file << ": tag " << t.id << " is also on the board";
  }
  EXPECT_EQ(DescribeBoard(*def, BoardKind::kAprilGrid),
            "aprilgrid 5x7 tag36h11 ids 100-134, tags 21.0 mm, gaps 10.5 mm");
}

TEST(Board, GapsTooNarrowForTheWhiteBordersAreErrors) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("kobito_board_" + std::to_string(::getpid()) + ".toml");
  auto load = [&](const std::string& grid) {
    std::ofstream(file, std::ios::trunc)
        << "[aprilgrid]\nfamily = \"tag36h11\"\nrows = 5\ncols = 7\n"
        << grid << "quad_decimate = 2.0\n[chessboard]\ninner_cols = 9\ninner_rows = 6\n"
        << "square_m = 0.022\n";
    auto def = LoadBoard(file);
    return def ? std::string("loaded") : def.error().message();
  };
  EXPECT_EQ(load("tag_size_m = 0.021\nspacing_m = 0.0105\nfirst_id = 100\n"), "loaded");
  EXPECT_EQ(load("tag_size_m = 0.021\nspacing_m = 0.004\nfirst_id = 100\n"),
            file.string() +
                ":6: aprilgrid.spacing_m: 0.0040 m leaves no room for the tags' white borders "
                "(at least 0.0053 m for tag36h11 tags of 0.0210 m)");
  std::filesystem::remove(file);
}

double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// A board file whose chessboard has one column less than the print: no board in any view, in
// bounded time. On these views (debug build) cv::findChessboardCorners spent 0.02-3.0 s of CPU
// per image, 1.9 s on average, and "found" an 8x6 part of the 9x6 board in one of them;
// findChessboardCornersSB about 0.7 s (0.2 s in a release build).
TEST(Board, AChessboardWithAnotherCornerCountIsNotFoundInBoundedTime) {
  const DefaultData d = LoadDefaultData();
  auto renderer = BoardRenderer::Create(d.board, BoardKind::kChessboard, d.synthetic_camera,
                                        d.def.synthetic.look);
  ASSERT_TRUE(renderer) << renderer.error().message();
  BoardDef wrong = d.board;
  wrong.chessboard.inner_cols -= 1;
  auto detector = BoardDetector::Create(wrong, BoardKind::kChessboard, d.def.edge_margin_px);
  auto right = BoardDetector::Create(d.board, BoardKind::kChessboard, d.def.edge_margin_px);
  ASSERT_TRUE(detector && right);
  const auto poses = ScriptedBoardPoses(d.synthetic_camera, d.board, BoardKind::kChessboard, 4, 21);
  double cpu = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const tracking::GrayImage image = renderer->Render(poses[i], i);
    const double start = CpuSeconds();
    EXPECT_TRUE(detector->Detect(image).empty()) << "view " << i;
    cpu += CpuSeconds() - start;
    EXPECT_EQ(right->Detect(image).size(), 54u) << "view " << i;
  }
  std::printf("wrong corner count: %.2f s of CPU per image\n", cpu / double(poses.size()));
  EXPECT_LT(cpu / double(poses.size()), 1.5);
}

}  // namespace
}  // namespace kobito::calibration
