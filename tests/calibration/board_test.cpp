// The board file: the defaults load and stay clear of the can's and the table's ids; mistakes
// name file, line and field.
#include "kobito/calibration/board.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/tracking_def.hpp"

namespace kobito::calibration {
namespace {

TEST(Board, DefaultBoardIdsAreClearOfTheCanAndTheTable) {
  auto def = LoadBoardDef(DefaultDataDir() / "calibration/board.toml");
  ASSERT_TRUE(def) << def.error().message();
  const AprilGridDef& g = def->aprilgrid;
  EXPECT_EQ(BoardPoints(*def, BoardKind::kAprilGrid).size(), size_t(4 * g.TagCount()));
  EXPECT_EQ(BoardPoints(*def, BoardKind::kChessboard).size(),
            size_t(def->chessboard.inner_cols * def->chessboard.inner_rows));
  for (const char* file : {"can_tags.toml", "table_tags.toml"}) {
    auto layout = tracking::LoadTagLayout(DefaultDataDir() / "tracking" / file);
    ASSERT_TRUE(layout) << layout.error().message();
    EXPECT_EQ(layout->family, g.family);
    for (const tracking::TagPlacement& t : layout->tags)
      EXPECT_FALSE(t.id >= g.first_id && t.id < g.first_id + g.TagCount())
          << file << ": tag " << t.id << " is also on the board";
  }
  EXPECT_EQ(DescribeBoard(*def, BoardKind::kAprilGrid),
            "aprilgrid 5x7 tag36h11 ids 100-134, tags 21.0 mm, gaps 10.5 mm");
}

TEST(Board, GapsTooNarrowForTheWhiteBordersAndIdsBeyondTheFamilyAreErrors) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("kobito_board_" + std::to_string(::getpid()) + ".toml");
  auto load = [&](const std::string& grid) {
    std::ofstream(file, std::ios::trunc)
        << "[aprilgrid]\nfamily = \"tag36h11\"\nrows = 5\ncols = 7\n"
        << grid << "quad_decimate = 2.0\n[chessboard]\ninner_cols = 9\ninner_rows = 6\n"
        << "square_m = 0.022\n";
    auto def = LoadBoardDef(file);
    return def ? std::string("loaded") : def.error().message();
  };
  EXPECT_EQ(load("tag_size_m = 0.021\nspacing_m = 0.0105\nfirst_id = 100\n"), "loaded");
  EXPECT_EQ(load("tag_size_m = 0.021\nspacing_m = 0.004\nfirst_id = 100\n"),
            file.string() +
                ":6: aprilgrid.spacing_m: 0.0040 m leaves no room for the tags' white borders "
                "(at least 0.0053 m for tag36h11 tags of 0.0210 m)");
  EXPECT_EQ(load("tag_size_m = 0.021\nspacing_m = 0.0105\nfirst_id = 560\n"),
            file.string() +
                ":7: aprilgrid.first_id: the board's ids 560-594 go beyond "
                "tag36h11's last id 586");
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace kobito::calibration
