// The Animator as the simulation drives it: action -> set, cross-fades without jumps, stand-up
// side chosen from how the body lies, determinism.
#include "kobito/animation/animator.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <numbers>
#include <string>

#include "kobito/config/data_dir.hpp"

// Counts heap allocations, to check the per-tick path makes none.
static std::size_t g_allocations = 0;
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace kobito::animation {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kDt = 1.0 / 60.0;
const glm::dquat kUpright(1, 0, 0, 0);

const CharacterAnimation& Kobito() {
  static const CharacterAnimation a = [] {
    auto r = LoadCharacterAnimation(DefaultDataDir(), "kobito");
    EXPECT_TRUE(r) << r.error().message();
    return r ? std::move(*r) : CharacterAnimation{};
  }();
  return a;
}

double MaxAngle(const Pose& a, const Pose& b) {
  double m = 0.0;
  for (size_t j = 0; j < a.local_rotations.size(); ++j)
    m = std::max(m, AngleBetween(a.local_rotations[j], b.local_rotations[j]));
  return m;
}

// Runs `ticks` ticks of `action` at forward speed v (m/s), returning the largest per-tick joint
// change; `pose` carries the previous output in and the last one out.
double Step(Animator& an, Pose& pose, Action action, double v, int ticks,
            const glm::dquat& q = kUpright) {
  double worst = 0.0;
  Pose next = pose;
  for (int i = 0; i < ticks; ++i) {
    EXPECT_TRUE(an.Update(q, q * glm::dvec3(0, 0, v), {}, kDt, action, next));
    worst = std::max(worst, MaxAngle(pose, next));
    pose = next;
  }
  return worst;
}

TEST(CharacterAnimation, MapsEveryActionToASet) {
  const CharacterAnimation& a = Kobito();
  ASSERT_EQ(a.sets.size(), 5u);
  EXPECT_DOUBLE_EQ(a.crossfade_s, 0.4);
  for (Action walking : {Action::kIdle, Action::kTurnLeft, Action::kTurnRight, Action::kWalk}) {
    Animator an(a);
    Pose p = RestPose(a.model.skeleton);
    ASSERT_TRUE(an.Update(kUpright, {}, {}, kDt, walking, p));
    EXPECT_EQ(an.set_name(), "walk") << ActionName(walking);
  }
}

TEST(Animator, WalkPhaseFollowsDistanceAndKIsReported) {
  Animator an(Kobito());
  Pose p = RestPose(Kobito().model.skeleton);
  Step(an, p, Action::kWalk, 0.15, 30);  // 0.075 m at stride 0.036 m: 2.083 cycles
  EXPECT_EQ(an.set_name(), "walk");
  EXPECT_NEAR(an.k()[kZ], 0.075 / 0.036 - 2.0, 1e-9);
  EXPECT_NEAR(an.k()[kThetaX], 0.0, 1e-12);
}

// The tick of a set change moves no more than one frame of normal motion (no jump). While the
// fade runs, the blend weight's own motion adds to the sets' motion: allowed 10% over normal.
constexpr double kFadeAllowance = 1.1;

// One frame's normal motion: the largest per-tick joint change of steady `action` at speed v.
double NormalMotion(Action action, double v) {
  Animator an(Kobito());
  Pose p = RestPose(Kobito().model.skeleton);
  Step(an, p, action, v, 60);
  return Step(an, p, action, v, 120);
}

TEST(Animator, CrossFadeMidStrideHasNoJumpBeyondOneFramesNormalMotion) {
  const double normal =
      std::max(NormalMotion(Action::kWalk, 0.06), NormalMotion(Action::kRun, 0.06));
  Animator an(Kobito());
  Pose pose = RestPose(Kobito().model.skeleton);
  Step(an, pose, Action::kWalk, 0.06, 50);  // 0.05 m: 1.39 cycles, mid-stride
  ASSERT_NEAR(an.k()[kZ], 0.389, 0.001);
  const double change = Step(an, pose, Action::kRun, 0.06, 1);  // the tick the set changes
  EXPECT_TRUE(an.fading());
  EXPECT_EQ(an.set_name(), "run");
  const int fade_ticks = int(std::lround(Kobito().crossfade_s * 60));  // 0.4 s: 24 ticks
  const double fade = Step(an, pose, Action::kRun, 0.06, fade_ticks - 1);
  EXPECT_FALSE(an.fading());
  std::printf("  per-tick joint change: normal %.2f deg, at the change %.2f deg, fading %.2f deg\n",
              normal / kDeg, change / kDeg, fade / kDeg);
  EXPECT_LE(change, normal);
  EXPECT_LE(fade, kFadeAllowance * normal);
}

TEST(Animator, ChangeDuringAFadeStartsFromTheBlendedPose) {
  const double normal =
      std::max({NormalMotion(Action::kWalk, 0.06), NormalMotion(Action::kRun, 0.06),
                NormalMotion(Action::kPush, 0.06)});
  Animator an(Kobito());
  Pose pose = RestPose(Kobito().model.skeleton);
  Step(an, pose, Action::kWalk, 0.06, 40);
  const int fade_ticks = int(std::lround(Kobito().crossfade_s * 60));
  Step(an, pose, Action::kRun, 0.06, fade_ticks / 3);  // a third of the way to run...
  ASSERT_TRUE(an.fading());
  const double change = Step(an, pose, Action::kPush, 0.06, 1);  // ...then push
  EXPECT_EQ(an.set_name(), "push");
  EXPECT_LE(change, normal);
  EXPECT_LE(Step(an, pose, Action::kPush, 0.06, fade_ticks), kFadeAllowance * normal);
  EXPECT_FALSE(an.fading());
}

TEST(Animator, StandUpSideIsChosenFromHowTheBodyLiesAndHeld) {
  const CharacterAnimation& a = Kobito();
  const glm::dvec3 x(1, 0, 0);
  Pose pose = RestPose(a.model.skeleton);
  Animator face_down(a);
  Step(face_down, pose, Action::kStandup, 0.0, 1, glm::angleAxis(80 * kDeg, x));
  EXPECT_EQ(face_down.set_name(), "stand_up_1");
  // Overshooting upright to a slight backward pitch does not switch sides mid stand-up.
  Step(face_down, pose, Action::kStandup, 0.0, 1, glm::angleAxis(-3 * kDeg, x));
  EXPECT_EQ(face_down.set_name(), "stand_up_1");
  Animator face_up(a);
  Step(face_up, pose, Action::kStandup, 0.0, 1, glm::angleAxis(-80 * kDeg, x));
  EXPECT_EQ(face_up.set_name(), "stand_up_2");
}

// A keyframes file whose [actions] table is `actions`, the defaults' space and sets otherwise.
Result<CharacterAnimation> LoadWithActions(const std::string& actions) {
  const std::filesystem::path keyframes = DefaultDataDir() / "keyframes";
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("animator_test_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(file) << "space = \"" << (keyframes / "kobito_space.toml").string()
                      << "\"\ncrossfade_s = 0.4\nsets = [\"" << (keyframes / "walk.toml").string()
                      << "\", \"" << (keyframes / "stand_up_1.toml").string() << "\"]\n[actions]\n"
                      << actions;
  auto anim = LoadCharacterAnimation(file);
  std::filesystem::remove(file);
  return anim;
}

TEST(CharacterAnimation, EveryActionMustBeMappedByItsStateLogName) {
  // Every action but the stand-up on the walk set, named from the one list (config/action.hpp),
  // so that a new action needs no line here.
  std::string walking;
  for (const std::string_view name : kActionNames)
    if (name != ActionName(Action::kStandup))
      walking += std::string(name) + " = { set = \"walk\" }\n";
  const auto missing = LoadWithActions(walking);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("animator_test_"), std::string::npos);
  EXPECT_NE(missing.error().message().find("action 'standup' is not mapped to a set"),
            std::string::npos)
      << missing.error().message();
  const auto unknown =
      LoadWithActions(walking + "standup = { set = \"stand_up_1\" }\ndance = { set = \"walk\" }\n");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message().find(
                "dance: unknown action (the actions are those of the state log)"),
            std::string::npos)
      << unknown.error().message();
  const auto all = LoadWithActions(walking + "standup = { set = \"stand_up_1\" }\n");
  ASSERT_TRUE(all) << all.error().message();
  EXPECT_EQ(all->sets[size_t(all->actions[size_t(Action::kStandup)].face_up)].name(), "stand_up_1");
}

TEST(Animator, RefusesBadInput) {
  Animator an(Kobito());
  Pose p = RestPose(Kobito().model.skeleton);
  EXPECT_FALSE(an.Update(kUpright, {}, {}, 0.0, Action::kWalk, p));
  EXPECT_FALSE(an.Update(kUpright, {std::nan(""), 0, 0}, {}, kDt, Action::kWalk, p));
  Pose wrong;
  EXPECT_FALSE(an.Update(kUpright, {}, {}, kDt, Action::kWalk, wrong));
}

TEST(Animator, UpdateDoesNotAllocate) {
  Animator an(Kobito());
  Pose p = RestPose(Kobito().model.skeleton);
  const Action actions[] = {Action::kWalk, Action::kRun, Action::kPush, Action::kStandup,
                            Action::kIdle};
  const std::size_t counting = g_allocations;
  int* volatile probe = new int(1);  // volatile: the pair may not be optimised away
  delete probe;
  ASSERT_EQ(g_allocations, counting + 1);  // the counter sees allocations
  const std::size_t before = g_allocations;
  for (int i = 0; i < 200; ++i) {  // set changes and cross-fades included
    const glm::dquat q = glm::angleAxis(0.02 * i, glm::dvec3(1, 0, 0));
    an.Update(q, q * glm::dvec3(0, 0, 0.06), {}, kDt, actions[(i / 20) % 5], p);
  }
  EXPECT_EQ(g_allocations, before);
}

TEST(Animator, SameInputsGiveBitIdenticalPoses) {
  const CharacterAnimation& a = Kobito();
  Animator one(a), two(a);
  Pose p1 = RestPose(a.model.skeleton), p2 = p1;
  const Action actions[] = {Action::kWalk,     Action::kRun,     Action::kPush,
                            Action::kTurnLeft, Action::kStandup, Action::kWalk};
  for (int i = 0; i < 300; ++i) {
    const glm::dquat q = glm::angleAxis(0.01 * i, glm::normalize(glm::dvec3(1, 2, 3)));
    const glm::dvec3 v(0.1 * std::sin(0.1 * i), 0, 0.2);
    ASSERT_TRUE(one.Update(q, v, {}, kDt, actions[i / 50], p1));
    ASSERT_TRUE(two.Update(q, v, {}, kDt, actions[i / 50], p2));
  }
  EXPECT_EQ(std::memcmp(&p1.root_m, &p2.root_m, sizeof p1.root_m), 0);
  EXPECT_EQ(std::memcmp(p1.local_rotations.data(), p2.local_rotations.data(),
                        p1.local_rotations.size() * sizeof(glm::dquat)),
            0);
}

}  // namespace
}  // namespace kobito::animation
