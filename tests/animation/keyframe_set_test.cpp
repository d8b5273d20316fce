// Keyframe sets over K: exact at keyframes, continuous everywhere (wrap seams included), and the
// shipped sets follow Table 1 of shared/METHOD.md.
#include "kobito/animation/keyframe_set.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "kobito/animation/animator.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito::animation {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

const CharacterAnimation& Kobito() {
  static const CharacterAnimation a = [] {
    auto r = LoadCharacterAnimation(DefaultDataDir(), "kobito");
    EXPECT_TRUE(r) << r.error().message();
    return r ? std::move(*r) : CharacterAnimation{};
  }();
  return a;
}

KPoint RandomK(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return {u(rng), u(rng), (2 * u(rng) - 1) * kPi, (u(rng) - 0.5) * kPi};
}

Pose Eval(const KeyframeSet& set, const KPoint& k) {
  Pose p = RestPose(Kobito().model.skeleton);
  EXPECT_TRUE((EvaluateJob{.set = &set, .at = k, .out = &p}.Run()));
  return p;
}

// Largest joint rotation between two poses, radians, and root distance in metres.
double MaxAngle(const Pose& a, const Pose& b) {
  double m = 0.0;
  for (size_t j = 0; j < a.local_rotations.size(); ++j)
    m = std::max(m, AngleBetween(a.local_rotations[j], b.local_rotations[j]));
  return m;
}

TEST(KeyframeSet, ShippedSetsFollowTable1) {
  const CharacterAnimation& a = Kobito();
  ASSERT_EQ(a.sets.size(), 5u);
  const std::vector<std::pair<std::string, size_t>> expected = {
      {"walk", 37}, {"run", 10}, {"push", 12}, {"stand_up_1", 8}, {"stand_up_2", 6}};
  for (const auto& [name, count] : expected) {
    const int i = a.FindSet(name);
    ASSERT_GE(i, 0) << name;
    EXPECT_EQ(a.sets[i].keyframe_count(), count) << name;
  }
  const KeyframeSet& walk = a.sets[a.FindSet("walk")];
  EXPECT_EQ(walk.axes(), (std::vector<int>{kThetaX, kThetaZ, kZ, kX}));
  EXPECT_GT(a.sets[a.FindSet("run")].stride_m(), walk.stride_m());  // run has the longer stride
}

TEST(KeyframeSet, ExactAtEveryKeyframeWhateverTheAxesItHoldsAlong) {
  std::mt19937 rng(1);
  for (const KeyframeSet& set : Kobito().sets)
    for (size_t i = 0; i < set.keyframe_count(); ++i)
      for (int trial = 0; trial < 4; ++trial) {
        KPoint k = RandomK(rng);
        for (int a = 0; a < kAxisCount; ++a)
          if (set.keyframe_at(i)[a]) k[a] = *set.keyframe_at(i)[a];
        // The same point written one period further round each wrapping axis (trial 1, 3).
        if (trial % 2) k[kX] += 1.0, k[kZ] -= 1.0, k[kThetaX] += 2 * kPi;
        const Pose want = set.keyframe_pose(i);
        const Pose got = Eval(set, k);
        EXPECT_LT(MaxAngle(got, want), 1e-6) << set.name() << " keyframe " << i;
        EXPECT_LT(glm::length(got.root_m - want.root_m), 1e-6) << set.name() << " keyframe " << i;
      }
}

// 10 000 random short paths through K, four in ten of them aimed across a wrap seam (x, z,
// theta_x) or into the clamp of theta_z: every joint turns by at most L times the step, L the set's
// stated Lipschitz constant; and L of the shipped sets is at most 10 rad per unit of K.
TEST(KeyframeSet, ContinuousAlongRandomPathsAndAcrossWrapSeams) {
  constexpr double kStatedMaxLipschitz = 10.0;
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& sets = Kobito().sets;
  std::vector<double> worst(sets.size(), 0.0);
  for (int path = 0; path < 10000; ++path) {
    const size_t s = path % sets.size();
    const KeyframeSet& set = sets[s];
    KPoint k = RandomK(rng), dir{};
    for (double& d : dir) d = n(rng);
    switch ((path / 5) % 10) {  // seams: start just short of one, heading across
      case 0:
        k[kX] = 0.995, dir[kX] = std::abs(dir[kX]) + 1;
        break;
      case 1:
        k[kZ] = 0.995, dir[kZ] = std::abs(dir[kZ]) + 1;
        break;
      case 2:
        k[kThetaX] = kPi - 0.005, dir[kThetaX] = std::abs(dir[kThetaX]) + 1;
        break;
      case 3:
        k[kThetaZ] = kPi / 2 - 0.005, dir[kThetaZ] = std::abs(dir[kThetaZ]) + 1;
        break;
      default:
        break;
    }
    double len = 0.0;
    for (double d : dir) len += d * d;
    const double step = (0.002 + 0.01 * u(rng)) / std::sqrt(len);
    Pose prev = Eval(set, k);
    for (int i = 0; i < 5; ++i) {
      for (int a = 0; a < kAxisCount; ++a) k[a] += step * dir[a];
      Pose next = Eval(set, k);
      const double ratio = MaxAngle(prev, next) / (step * std::sqrt(len));
      worst[s] = std::max(worst[s], ratio);
      ASSERT_LE(ratio, set.lipschitz_rad()) << set.name() << " path " << path;
      prev = std::move(next);
    }
  }
  for (size_t s = 0; s < sets.size(); ++s) {
    EXPECT_LE(sets[s].lipschitz_rad(), kStatedMaxLipschitz) << sets[s].name();
    std::printf("  %-11s Lipschitz bound %5.2f rad per unit of K, largest seen %5.2f\n",
                sets[s].name().c_str(), sets[s].lipschitz_rad(), worst[s]);
  }
}

TEST(KeyframeSet, WalkLegsSwingInPhaseWithTheGait) {
  const CharacterAnimation& a = Kobito();
  const KeyframeSet& walk = a.sets[a.FindSet("walk")];
  const int thigh_l = a.model.skeleton.Find("thigh_l"), thigh_r = a.model.skeleton.Find("thigh_r");
  auto pitch_deg = [](const glm::dquat& q) { return 2 * std::atan2(q.x, q.w) / kDeg; };
  // z = 0: left foot forward (negative pitch swings a hanging leg forward); z = 0.5: right.
  const Pose p0 = Eval(walk, {0, 0.0, 0, 0}), p5 = Eval(walk, {0, 0.5, 0, 0});
  // The thighs swing from 21 degrees forward to 27 back (walk.toml's stride).
  EXPECT_NEAR(pitch_deg(p0.local_rotations[thigh_l]), -21, 0.5);
  EXPECT_NEAR(pitch_deg(p0.local_rotations[thigh_r]), 27, 0.5);
  EXPECT_NEAR(pitch_deg(p5.local_rotations[thigh_l]), 27, 0.5);
  EXPECT_NEAR(pitch_deg(p5.local_rotations[thigh_r]), -21, 0.5);
  // Across the gait seam z = 11/12 -> 1 the cycle closes: z = 0.999 is close to z = 0.
  EXPECT_LT(MaxAngle(Eval(walk, {0, 0.999, 0, 0}), p0), 1.0 * kDeg);
}

// F advances z by distance / stride, so a stance foot that travels backwards by stride / 2 over
// the half cycle it is down stays put on the table: the feet do not slide.
TEST(KeyframeSet, WalkStanceFootStaysPutOnTheGround) {
  const CharacterAnimation& a = Kobito();
  const KeyframeSet& walk = a.sets[a.FindSet("walk")];
  const Skeleton& s = a.model.skeleton;
  const int foot = s.Find("foot_l");
  std::vector<glm::dmat4> T(s.size());
  auto ankle = [&](double z) {
    BodyTransforms(s, Eval(walk, {0, z, 0, 0}), T);
    return glm::dvec3(T[foot][3]);
  };
  const glm::dvec3 start = ankle(0.0);
  double slide = 0.0, lift = 0.0;
  for (int i = 0; i <= 50; ++i) {  // left stance: z in [0, 0.5]
    const double z = 0.5 * i / 50;
    const glm::dvec3 p = ankle(z);
    // In the table frame the foot is at p.z + distance walked = p.z + z * stride.
    slide = std::max(slide, std::abs(p.z + z * walk.stride_m() - start.z));
    lift = std::max(lift, std::abs(p.y - start.y));
  }
  std::printf("  stance foot slides %.2f mm and lifts %.2f mm over the half cycle\n", slide * 1e3,
              lift * 1e3);
  EXPECT_LT(slide, 0.001);  // m
  EXPECT_LT(lift, 0.001);
}

TEST(KeyframeSet, ClampedAxisHoldsItsEndKeyframes) {
  const CharacterAnimation& a = Kobito();
  const KeyframeSet& walk = a.sets[a.FindSet("walk")];
  EXPECT_LT(MaxAngle(Eval(walk, {0, 0, 0, 2.0}), Eval(walk, {0, 0, 0, kPi / 2})), 1e-12);
  EXPECT_LT(MaxAngle(Eval(walk, {0, 0, 0, -3.0}), Eval(walk, {0, 0, 0, -kPi / 2})), 1e-12);
}

TEST(KeyframeSet, PosesComeFromAGltfAnimationWithJointNamesMatched) {
  const std::string dir = std::string(KOBITO_TEST_DATA_DIR) + "/animation/";
  auto f = LoadKeyframeSetFile(dir + "from_gltf.toml");
  ASSERT_TRUE(f) << f.error().message();
  const Skeleton& s = f->model.skeleton;
  auto pitch_deg = [](const glm::dquat& q) { return 2 * std::atan2(q.x, q.w) / kDeg; };
  const Pose half = f->set.keyframe_pose(0), end = f->set.keyframe_pose(1);
  EXPECT_NEAR(pitch_deg(half.local_rotations[s.Find("thigh_l")]), -30.0, 1e-4);  // slerp, t = 0.5
  EXPECT_NEAR(pitch_deg(half.local_rotations[s.Find("head")]), 10.0, 1e-4);      // the file's own
  EXPECT_NEAR(half.root_m.y, 0.028, 1e-7);
  EXPECT_NEAR(pitch_deg(end.local_rotations[s.Find("thigh_l")]), -60.0, 1e-4);
  EXPECT_NEAR(pitch_deg(end.local_rotations[s.Find("head")]), 30.0, 1e-4);
  EXPECT_NEAR(end.root_m.y, 0.030, 1e-7);
  EXPECT_NEAR(pitch_deg(end.local_rotations[s.Find("thigh_r")]), 0.0, 1e-12);  // not animated

  auto bad = LoadKeyframeSetFile(dir + "gltf_unknown_animation.toml");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().where, dir + "gltf_unknown_animation.toml:7");
  EXPECT_EQ(bad.error().what,
            "set 'bad', keyframe 0: " + dir + "kick.gltf: no animation named 'jump'");
}

TEST(EvaluateJob, RefusesBadInputWithoutTouchingTheOutput) {
  const KeyframeSet& set = Kobito().sets[0];
  Pose p = RestPose(Kobito().model.skeleton);
  const Pose before = p;
  EXPECT_FALSE((EvaluateJob{.set = nullptr, .at = {}, .out = &p}.Run()));
  EXPECT_FALSE((EvaluateJob{.set = &set, .at = {0, std::nan(""), 0, 0}, .out = &p}.Run()));
  Pose small;
  EXPECT_FALSE((EvaluateJob{.set = &set, .at = {}, .out = &small}.Run()));
  EXPECT_EQ(p.local_rotations, before.local_rotations);
}

}  // namespace
}  // namespace kobito::animation
