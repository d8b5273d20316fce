// The state log: its fields as shared/DESIGN.md gives them, byte-identical reruns, and a golden
// hash of the `trio` scenario.
#include "kobito/runtime/state_log.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "../sim/sim_fixture.hpp"

namespace kobito::runtime {
namespace {

std::string RunLog(const std::string& scenario, double seconds, std::uint64_t seed = 0) {
  const sim::DefaultData& d = sim::DefaultData::Get();
  auto s = d.scenarios.Find(scenario);
  EXPECT_TRUE(s);
  auto run = sim::ScenarioRun::Create(d.world, d.character, d.scenarios, **s, {.seed = seed});
  EXPECT_TRUE(run);
  static const auto animation =
      animation::LoadCharacterAnimation(DefaultDataDir(), d.character.name);
  EXPECT_TRUE(animation) << animation.error().message();
  KobitoPoses poses(*animation);
  std::string log = StateLogHeader(scenario, run->world(), seed).value() + "\n";
  for (int i = 0; i < int(seconds * d.world.tick_hz); ++i) {
    run->Tick();
    poses.Update(run->world());
    log += StateLogLine(run->world(), poses).value() + "\n";
  }
  return log;
}

std::uint64_t Fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  return h;
}

TEST(StateLog, LineHasTheDesignFields) {
  std::string log = RunLog("push", 1.0 / 60);
  const std::string line = log.substr(log.find('\n') + 1);
  for (const char* field :
       {"\"t\":0.016667", "\"frame\":1", "\"can\":{\"p\":[", "\"q\":[", "\"tracked\":false",
        "\"held\":false", "\"kobitos\":[{\"id\":0", "\"v\":[", "\"w\":[", "\"posture\":\"normal\"",
        "\"action\":\"turn_", "\"set\":\"walk\"", "\"k\":[0.0"})
    EXPECT_NE(line.find(field), std::string::npos) << field << " in " << line;
}

TEST(StateLog, HeaderNamesFormatAndVersion) {
  std::string log = RunLog("trio", 0.0);
  EXPECT_EQ(log.rfind("{\"format\":\"kobito-state-log\",\"version\":1,\"scenario\":\"trio\"", 0),
            0u)
      << log;
}

TEST(StateLog, TwoRunsAreByteIdentical) {
  for (const char* scenario : {"poke-left", "upside-down"})
    EXPECT_EQ(RunLog(scenario, 5.0, 3), RunLog(scenario, 5.0, 3)) << scenario;
}

// The golden hash pins the whole simulation: a change to physics, AI or data changes it. When a
// change is meant, regenerate with KOBITO_REGENERATE_GOLDEN=1 and say why in the commit.
TEST(StateLog, TrioMatchesTheGoldenHash) {
  const std::string golden = std::string(KOBITO_TEST_DATA_DIR) + "/golden/trio_30s.fnv1a";
  const std::uint64_t hash = Fnv1a(RunLog("trio", 30.0));
  if (std::getenv("KOBITO_REGENERATE_GOLDEN")) {
    std::ofstream(golden) << std::hex << hash << "\n";
    GTEST_SKIP() << "wrote " << golden;
  }
  std::ifstream in(golden);
  ASSERT_TRUE(in) << "missing " << golden;
  std::uint64_t expected = 0;
  in >> std::hex >> expected;
  EXPECT_EQ(hash, expected) << std::hex << "trio state log hash " << hash << ", golden "
                            << expected;
}

}  // namespace
}  // namespace kobito::runtime
