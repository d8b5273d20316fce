// The actuator calibration's fit: a known stage->table transform back from its points, exactly
// without noise and to a fraction of a millimetre with tracker-like noise; a point where the can
// slipped off the magnet is dropped; a mirrored stage is recognised; the saved [actuator] section
// keeps the rest of the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "kobito/calibration/actuator_calibration.hpp"

namespace kobito::calibration {
namespace {

constexpr double kDeg = M_PI / 180;

// The fit these tests are written for: rigid, unmirrored, points off by more than 5 mm dropped, 4
// needed (an installation's options are its actuator_calibration.toml's).
constexpr StageFitOptions kRigid{
    .mirrored = false, .scale = false, .outlier_m = 0.005, .min_points = 4};

// A 4 x 3 grid over the workspace, mapped through `truth`, with noise of `sigma_m` per axis.
std::vector<StagePoint> Grid(const StageTransform& truth, double sigma_m, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<StagePoint> points;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      const glm::dvec2 s(-0.45 + 0.3 * i, -0.25 + 0.25 * j);
      points.push_back({s, truth.ToTable(s) + glm::dvec2(noise(rng), noise(rng))});
    }
  return points;
}

// The largest distance between the two transforms' images of the workspace corners, metres.
double WorstCorner(const StageTransform& a, const StageTransform& b) {
  double worst = 0;
  for (glm::dvec2 c : {glm::dvec2(-0.54, -0.34), glm::dvec2(0.54, -0.34), glm::dvec2(-0.54, 0.34),
                       glm::dvec2(0.54, 0.34)})
    worst = std::max(worst, glm::length(a.ToTable(c) - b.ToTable(c)));
  return worst;
}

TEST(ActuatorFit, RecoversAKnownMountExactlyFromNoiselessPoints) {
  const StageTransform truth = StageTransform::Similarity(3.5 * kDeg, 1.0, {0.031, -0.024});
  auto fit = FitStageTransform(Grid(truth, 0, 1), kRigid);
  ASSERT_TRUE(fit) << fit.error().message();
  EXPECT_LT(WorstCorner(fit->T_table_stage, truth), 1e-9);
  EXPECT_NEAR(fit->angle_rad, 3.5 * kDeg, 1e-12);
  EXPECT_EQ(fit->inliers, 12);
  EXPECT_LT(fit->rms_m, 1e-12);
  EXPECT_FALSE(fit->mirrored);
}

TEST(ActuatorFit, RecoversScaleAndMirrorWhenAsked) {
  const StageTransform truth = StageTransform::Similarity(-20 * kDeg, 1.01, {0.05, 0.02}, true);
  auto fit = FitStageTransform(
      Grid(truth, 0, 1), {.mirrored = true, .scale = true, .outlier_m = 0.005, .min_points = 4});
  ASSERT_TRUE(fit) << fit.error().message();
  EXPECT_TRUE(fit->mirrored);
  EXPECT_NEAR(fit->scale, 1.01, 1e-12);
  EXPECT_LT(WorstCorner(fit->T_table_stage, truth), 1e-9);
}

TEST(ActuatorFit, NoisyPointsGiveTheMountWithinAMillimetre) {
  const StageTransform truth = StageTransform::Similarity(-4 * kDeg, 1.0, {-0.02, 0.035});
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    auto fit = FitStageTransform(Grid(truth, 0.0005, seed), kRigid);  // 0.5 mm per axis
    ASSERT_TRUE(fit) << fit.error().message();
    EXPECT_LT(WorstCorner(fit->T_table_stage, truth), 1e-3) << "seed " << seed;
    EXPECT_NEAR(fit->rms_m, 0.0005 * std::sqrt(2.0), 0.0004);
    EXPECT_EQ(fit->inliers, 12);
  }
}

TEST(ActuatorFit, DropsAPointWhereTheCanSlippedOffTheMagnet) {
  const StageTransform truth = StageTransform::Similarity(2 * kDeg, 1.0, {0.01, 0.02});
  std::vector<StagePoint> points = Grid(truth, 0.0003, 7);
  points[5].table_xz_m += glm::dvec2(0.012, -0.009);  // 15 mm behind the magnet
  auto fit = FitStageTransform(points, kRigid);
  ASSERT_TRUE(fit) << fit.error().message();
  EXPECT_FALSE(fit->inlier[5]);
  EXPECT_EQ(fit->inliers, 11);
  EXPECT_NEAR(fit->residual_m[5], 0.015, 0.002);
  EXPECT_LT(WorstCorner(fit->T_table_stage, truth), 1e-3);
}

TEST(ActuatorFit, RefusesTooFewPointsAndPointsOnALine) {
  const StageTransform truth;
  std::vector<StagePoint> points = Grid(truth, 0, 1);
  auto few = FitStageTransform(std::span(points).first(3), kRigid);
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().message().find("3 of 3 points left"), std::string::npos)
      << few.error().message();
  auto line = FitStageTransform(std::span(points).first(4), kRigid);  // one row
  ASSERT_FALSE(line);
  EXPECT_NE(line.error().message().find("lie on a line"), std::string::npos)
      << line.error().message();
}

TEST(ActuatorFit, PoseRoundTripKeepsTheMount) {
  for (bool mirrored : {false, true}) {
    const StageTransform truth = StageTransform::Similarity(7 * kDeg, 1.0, {0.03, -0.01}, mirrored);
    const Pose T = truth.ToPose(-0.02);
    EXPECT_NEAR(T.p.y, -0.02, 1e-12);
    EXPECT_LT(WorstCorner(StageTransform::FromPose(T), truth), 1e-12);
  }
}

TEST(ActuatorSection, ReplacesTheOldSectionAndKeepsTheRest) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("kobito_actuator_section_" + std::to_string(::getpid()) + ".toml");
  {
    std::ofstream out(file);
    out << "version = 1 # a comment\n\n[camera]\ncard = \"x\"\n\n[actuator]\np = [9.0, 9.0, "
           "9.0]\nq = [1.0, 0.0, 0.0, 0.0]\n\n[display]\nmonitor = 0\n";
  }
  const Pose T{{0.01, -0.02, 0.03}, {1, 0, 0, 0}};
  ASSERT_TRUE(SaveActuatorSection(file, T, "test"));
  std::ifstream in(file);
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  EXPECT_EQ(text,
            "version = 1 # a comment\n\n[camera]\ncard = \"x\"\n\n"
            "[actuator]\n# test\np = [0.010000, -0.020000, 0.030000]\n"
            "q = [1.000000000, 0.000000000, 0.000000000, 0.000000000]\n\n[display]\nmonitor = 0\n");
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".partial"));
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace kobito::calibration
