// Layouts from apriltag_ros's tag bundles: the default can layout, written as apriltag_ros
// describes it, imports to the same tags; a bad file is refused naming file, line and field.
#include "kobito/tracking/layout_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "apriltag_ros_fixture.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito::tracking {
namespace {

class AprilTagRosImport : public testing::Test {
 protected:
  void SetUp() override {
    file_ = std::filesystem::temp_directory_path() /
            ("kobito_apriltag_ros_" + std::to_string(::getpid()) + ".yaml");
    auto can = LoadTagLayout(DefaultDataDir() / "tracking/can_tags.toml");
    ASSERT_TRUE(can) << can.error().message();
    can_ = *can;
  }
  void TearDown() override { std::filesystem::remove(file_); }
  std::string Import(const std::string& yaml, const std::string& bundle = "") {
    std::ofstream(file_, std::ios::trunc) << yaml;
    auto layout = ImportAprilTagRosBundle(file_, bundle, "tag36h11", "");
    return layout ? "imported" : layout.error().message();
  }
  std::filesystem::path file_;
  TagLayout can_;
};

TEST_F(AprilTagRosImport, TheCanBundleImportsToTheHandWrittenLayout) {
  std::ofstream(file_) << AprilTagRosYaml(can_, "tea_can");
  auto layout = ImportAprilTagRosBundle(file_, "", "tag36h11", "can");
  ASSERT_TRUE(layout) << layout.error().message();
  EXPECT_EQ(layout->name, "can");
  EXPECT_EQ(layout->family, "tag36h11");
  ASSERT_EQ(layout->tags.size(), can_.tags.size());
  for (size_t i = 0; i < can_.tags.size(); ++i) {
    const TagPlacement &a = layout->tags[i], &b = can_.tags[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.size_m, b.size_m);
    // Every corner where the hand-written layout has it (the corner order is the detector's).
    const auto ca = TagCornersInTag(a.size_m), cb = TagCornersInTag(b.size_m);
    for (int k = 0; k < 4; ++k)
      EXPECT_LT(glm::length(a.T_object_tag * ca[k] - b.T_object_tag * cb[k]), 1e-9)
          << "tag " << a.id << " corner " << k;
  }
  // Written and read back as tracking reads layouts.
  const auto toml = file_.string() + ".toml";
  std::ofstream(toml) << TagLayoutToml(*layout, "imported");
  auto read = LoadTagLayout(toml);
  std::filesystem::remove(toml);
  ASSERT_TRUE(read) << read.error().message();
  for (size_t i = 0; i < can_.tags.size(); ++i) {
    EXPECT_EQ(read->tags[i].T_object_tag.p, layout->tags[i].T_object_tag.p);
    const glm::dquat q = layout->tags[i].T_object_tag.q;
    EXPECT_EQ(read->tags[i].T_object_tag.q, q.w < 0 ? -q : q);
  }
}

TEST_F(AprilTagRosImport, BadFilesAreRefusedNamingFileLineAndField) {
  const std::string f = file_.string();
  const std::string good = AprilTagRosYaml(can_, "tea_can");
  auto with = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  EXPECT_EQ(Import(good), "imported");
  EXPECT_EQ(Import(with("{id: 1, size: 0.059999999999999998, ", "{id: 1, ")),
            f + ":13: tag_bundles[0].layout[1]: missing field 'size'");
  EXPECT_EQ(Import(with("{id: 2, size: 0.059999999999999998, ", "{id: 2, size: big, ")),
            f + ":14: tag_bundles[0].layout[2].size: expected a finite number, found 'big'");
  EXPECT_EQ(Import(with("{id: 3, ", "{id: 3, roll: 0.1, ")),
            f + ":15: tag_bundles[0].layout[3].roll: unknown field (a bundle's tag has id, size, "
                "x, y, z, qw, qx, qy, qz)");
  EXPECT_EQ(Import(with("{id: 3, ", "{id: 4, ")),
            f + ":16: tag_bundles[0].layout[4].id: tag 4 appears twice in the bundle");
  EXPECT_EQ(Import(with("{id: 3, ", "{id: 3, ")), "imported");
  const size_t tag0 = good.find("{id: 0,");
  std::string not_unit = good;
  not_unit.replace(tag0, good.find('}', tag0) + 1 - tag0,
                   "{id: 0, size: 0.06, qw: 0.5, qx: 0.5, qy: 0.5}");
  EXPECT_EQ(Import(not_unit),
            f + ":12: tag_bundles[0].layout[0].qw: qw, qx, qy, qz must be a unit quaternion "
                "(norm 0.866025)");
  EXPECT_TRUE(Import(with("layout:", "layout: [")).starts_with(f + ":"));
  EXPECT_NE(Import(with("layout:", "layout: [")).find(": YAML syntax error: "), std::string::npos)
      << Import(with("layout:", "layout: ["));
  EXPECT_EQ(Import(good, "box"),
            f + ":7: tag_bundles: no bundle named 'box' (the file has: tea_can)");
  EXPECT_EQ(
      Import(with("tag_bundles:\n  [\n", "tag_bundles:\n  [\n    {name: 'lid', layout: []},\n")),
      f + ":7: tag_bundles: 2 bundles (lid, tea_can): choose one with --bundle NAME");
  EXPECT_EQ(Import("standalone_tags:\n  [\n    {id: 0, size: 0.05},\n  ]\n"),
            f + ": tag_bundles: no tag bundle in the file (standalone_tags have no poses relative "
                "to each other, so they make no layout: describe the object's tags as a bundle)");
  EXPECT_EQ(Import("- 1\n- 2\n"), f + ": not an apriltag_ros tags file: expected a map with "
                                      "tag_bundles (and standalone_tags) at the top level");
}

}  // namespace
}  // namespace kobito::tracking
