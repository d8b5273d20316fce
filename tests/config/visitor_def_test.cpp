// visitor.toml: the default loads; a user's file inherits what it leaves out; a script that does
// not fit the table or the Kobitos is refused naming file, line and field.
#include "kobito/config/visitor_def.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "edited_copy.hpp"
#include "fallback.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/world_def.hpp"

namespace kobito {
namespace {

// The default world's table and can, the default Kobito's height.
DemoGeometry Geometry() {
  const WorldDef world = LoadWorldDef(DefaultDataDir() / "world.toml").value();
  return {{world.table_size_m.x, world.table_size_m.z},
          world.can_size_m,
          LoadCharacterDef(DefaultDataDir() / "kobito.toml").value().height_m};
}

Result<VisitorDef> Load(const std::filesystem::path& file) {
  return LoadVisitorDef(file, Geometry());
}

TEST(VisitorDef, DefaultLoads) {
  auto def = Load(DefaultVisitorFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->seed, 1u);
  EXPECT_EQ(def->rest_s, glm::dvec2(4.0, 7.0));
  EXPECT_EQ(def->poke_directions, 8);
  EXPECT_EQ(def->carry_height_m, 0.16);
}

TEST(VisitorDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultVisitorFile(), Load);
}

TEST(VisitorDef, BadScriptIsAnErrorNamingFileLineAndField) {
  auto def =
      Load(test_support::EditedDefault("visitor.toml", "height_m = 0.16", "height_m = 0.11"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(std::regex_search(def.error().message(),
                                std::regex(R"(visitor\.toml:\d+: carry\.height_m: a carried can )"
                                           R"(must clear the Kobitos' heads)")))
      << def.error().message();
}

}  // namespace
}  // namespace kobito
