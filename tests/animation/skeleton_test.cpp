// The Kobito model: its skeleton, rest pose and forward kinematics in the body frame.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "kobito/animation/model.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito::animation {
namespace {

TEST(Model, KobitoHasFifteenJointsParentsFirst) {
  auto m = LoadModel(DefaultDataDir() / "models/kobito.gltf");
  ASSERT_TRUE(m) << m.error().message();
  const Skeleton& s = m->skeleton;
  ASSERT_EQ(s.size(), 15u);
  EXPECT_EQ(s.names[0], "pelvis");
  EXPECT_EQ(s.parents[0], -1);
  for (size_t j = 1; j < s.size(); ++j) EXPECT_LT(s.parents[j], static_cast<int>(j));
  for (const char* name : {"spine", "head", "hat", "hat_tip", "upper_arm_l", "lower_arm_r",
                           "thigh_l", "shin_r", "foot_l"})
    EXPECT_GE(s.Find(name), 0) << name;
  EXPECT_EQ(m->meshes.size(), 15u);
  EXPECT_EQ(m->meshes[s.Find("hat_tip")].indices.size(), 18u);  // a pyramid: 6 triangles
}

TEST(Model, RestPoseStandsOnTheGroundAtTheBodysHeight) {
  auto m = LoadModel(DefaultDataDir() / "models/kobito.gltf");
  ASSERT_TRUE(m);
  const Skeleton& s = m->skeleton;
  std::vector<glm::dmat4> T(s.size());
  BodyTransforms(s, RestPose(s), T);
  double lo = 1, hi = -1;
  for (size_t j = 0; j < s.size(); ++j)
    for (const glm::dvec3& p : m->meshes[j].positions_m) {
      const double y = (T[j] * glm::dvec4(p, 1.0)).y;
      lo = std::min(lo, y), hi = std::max(hi, y);
    }
  EXPECT_NEAR(lo, 0.0, 1e-6);     // soles on the ground (body origin)
  EXPECT_NEAR(hi, 0.0835, 1e-6);  // hat tip just under the body's 0.085 m
}

TEST(Model, RotatingAJointMovesItsChildren) {
  auto m = LoadModel(DefaultDataDir() / "models/kobito.gltf");
  ASSERT_TRUE(m);
  const Skeleton& s = m->skeleton;
  Pose pose = RestPose(s);
  const int thigh = s.Find("thigh_l"), foot = s.Find("foot_l");
  pose.local_rotations[thigh] = glm::angleAxis(-std::numbers::pi / 2, glm::dvec3(1, 0, 0));
  std::vector<glm::dmat4> T(s.size());
  BodyTransforms(s, pose, T);
  // Thigh raised 90 degrees forwards: the ankle is 22 mm in front of the hip, at hip height.
  EXPECT_NEAR(T[foot][3].z - T[thigh][3].z, 0.022, 1e-9);
  EXPECT_NEAR(T[foot][3].y, T[thigh][3].y, 1e-9);
}

TEST(Model, MissingFileNamesIt) {
  auto m = LoadModel("/nonexistent/k.gltf");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().where, "/nonexistent/k.gltf");
}

// A copy of the default model, edited (from -> to), in a fresh folder; what loading it says.
std::string LoadEdited(const std::string& name, const std::string& from, const std::string& to) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kobito_model_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ifstream in(DefaultDataDir() / "models/kobito.gltf");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  std::ofstream(dir / "kobito.gltf") << text;
  auto m = LoadModel(dir / "kobito.gltf");
  std::filesystem::remove_all(dir);
  return m ? "loaded" : m.error().message();
}

TEST(Model, AFolderIsNoModelNorBuffer) {
  auto m = LoadModel(DefaultDataDir() / "models");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message().find("models: is a folder, not a file"), std::string::npos)
      << m.error().message();
  const std::string buffer = LoadEdited("buffer", "\"uri\": \"data:", "\"uri\": \".\", \"x\": \"");
  EXPECT_NE(buffer.find("is a folder, not a file"), std::string::npos) << buffer;
}

TEST(Model, AnAccessorOffsetNear2To64IsOutOfItsBuffer) {
  const std::string m = LoadEdited("offset", "\"bufferView\": 0,",
                                   "\"bufferView\": 0, \"byteOffset\": 18446744073709551608,");
  EXPECT_TRUE(
      m.ends_with("kobito.gltf: node 'pelvis': a primitive needs float POSITION and "
                  "NORMAL and indices"))
      << m;
}

TEST(Model, AJointChainDeeperThanAnyCharacterIsRefused) {
  // 200 000 nodes, each the only child of the one before.
  std::string nodes;
  for (int i = 0; i < 200'000; ++i)
    nodes += fmt::format("{}{{\"children\": [{}]}}", i ? ", " : "", i + 1);
  nodes += ", {}";
  const auto file = std::filesystem::temp_directory_path() /
                    ("kobito_model_chain_" + std::to_string(::getpid()) + ".gltf");
  std::ofstream(file) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],)"
                      << " \"nodes\": [" << nodes << "]}";
  auto m = LoadModel(file);
  std::filesystem::remove(file);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message(),
            file.string() + ": node 65: the joint chain is deeper than 64 joints");
}

}  // namespace
}  // namespace kobito::animation
