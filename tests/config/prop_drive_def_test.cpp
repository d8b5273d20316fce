// prop_drive.toml: the default loads; a user's file inherits what it leaves out; bad values name
// file, line and field.
#include "kobito/config/prop_drive_def.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "edited_copy.hpp"
#include "fallback.hpp"

namespace kobito {
namespace {

TEST(PropDriveDef, DefaultLoads) {
  auto def = LoadPropDriveDef(DefaultPropDriveFile());
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->drive.vid, 0x1209);
  EXPECT_EQ(def->drive.command_period_ms, 10);
  EXPECT_EQ(def->drive.speed_m_s, 0.3);
  EXPECT_EQ(def->sim.firmware, (std::array<int, 3>{0, 1, 0}));
  EXPECT_EQ(def->sim.travel_max_m, glm::dvec2(0.6, 0.4));
}

TEST(PropDriveDef, AKeyLeftOutOfAUsersFileIsTheDefaultFiles) {
  test_support::ExpectEveryKeyFallsBackToTheDefault(DefaultPropDriveFile(), LoadPropDriveDef);
}

TEST(PropDriveDef, HeartbeatFasterThanTheCommandsNamesFileLineAndField) {
  auto def = LoadPropDriveDef(
      test_support::EditedDefault("prop_drive.toml", R"(heartbeat_ms = \d+)", "heartbeat_ms = 5"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(std::regex_search(
      def.error().message(),
      std::regex(
          R"(prop_drive\.toml:\d+: link\.heartbeat_ms: must be at least command_period_ms)")))
      << def.error().message();
}

TEST(PropDriveDef, FirmwareMajorAbove255IsRefused) {
  auto def = LoadPropDriveDef(test_support::EditedDefault(
      "prop_drive.toml", R"(firmware = \[[^\]]*\])", "firmware = [256, 0, 0]"));
  ASSERT_FALSE(def);
  EXPECT_NE(def.error().message().find("sim.firmware: expected [major, minor, patch]"),
            std::string::npos)
      << def.error().message();
}

}  // namespace
}  // namespace kobito
