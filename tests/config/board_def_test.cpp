// calibration/board.toml as config/ reads it, whole: the default loads; ids beyond the family and
// missing fields name file, line and field. (tests/calibration/board_test.cpp: the gaps checked
// against the family's white border, the boards' points.)
#include "kobito/config/board_def.hpp"

#include <gtest/gtest.h>

#include "edited_copy.hpp"

namespace kobito {
namespace {

const TagFamilies kFamilies = {{"tag36h11", 587}, {"tag16h5", 30}};

std::string ErrorOf(const std::filesystem::path& file) {
  auto def = LoadBoardDef(file, kFamilies);
  return def ? std::string("loaded") : def.error().message();
}

TEST(BoardDef, DefaultLoads) {
  auto def = LoadBoardDef(DefaultBoardFile(), kFamilies);
  ASSERT_TRUE(def) << def.error().message();
  const AprilGridDef& g = def->aprilgrid;
  EXPECT_EQ(g.family, "tag36h11");
  EXPECT_EQ(g.TagCount(), 35);
  EXPECT_EQ(g.first_id, 100);
  EXPECT_EQ(g.tag_size_m, 0.021);
  EXPECT_EQ(g.quad_decimate, 2.0);
  // The second tag of the second row: one pitch (tag + gap) right and down of the first.
  EXPECT_NEAR(g.TagCentre(1, 1).x, 0.0105 + 0.0315, 1e-12);
  EXPECT_NEAR(g.TagCentre(1, 1).y, 0.0105 + 0.0315, 1e-12);
  EXPECT_EQ(def->chessboard.inner_cols, 9);
  EXPECT_EQ(def->chessboard.square_m, 0.022);
}

TEST(BoardDef, IdsBeyondTheFamilyNameFileLineAndField) {
  const auto file =
      test_support::EditedDefault("calibration/board.toml", "first_id = 100", "first_id = 560");
  EXPECT_EQ(ErrorOf(file), file.string() +
                               ":15: aprilgrid.first_id: the board's ids 560-594 go "
                               "beyond tag36h11's last id 586");
}

TEST(BoardDef, AFamilyTheDetectorLacksIsNamed) {
  const auto file = test_support::EditedDefault("calibration/board.toml", R"(family = "tag36h11")",
                                                R"(family = "tag25h9")");
  EXPECT_EQ(ErrorOf(file), file.string() + ":8: aprilgrid.family: unknown tag family 'tag25h9'");
}

TEST(BoardDef, TheFileIsReadWholeAndAFieldLeftOutIsNamed) {
  const auto file =
      test_support::EditedDefault("calibration/board.toml", R"(square_m = 0\.022)", "");
  EXPECT_EQ(ErrorOf(file), file.string() + ":18: chessboard: missing field 'square_m'");
}

}  // namespace
}  // namespace kobito
