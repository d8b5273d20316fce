// The collision-shape wireframe's edges: a hull's real edges, never a face's diagonal.
#include <gtest/gtest.h>

#include <algorithm>

#include "kobito/config/data_dir.hpp"
#include "overlay.hpp"

namespace kobito::window {
namespace {

using Edges = std::vector<std::array<int, 2>>;

TEST(HullEdges, BoxHasTwelveEdgesAndNoDiagonals) {
  std::vector<glm::dvec3> box;
  for (int i = 0; i < 8; ++i)
    box.emplace_back(i & 1 ? 0.02 : -0.02, i & 2 ? 0.08 : 0.0, i & 4 ? 0.01 : -0.01);
  const Edges edges = HullEdges(box);
  EXPECT_EQ(edges.size(), 12u);
  for (const auto& [a, b] : edges) {
    const int differing = __builtin_popcount(unsigned(a ^ b));
    EXPECT_EQ(differing, 1) << a << "-" << b << " is not a box edge";
  }
}

TEST(HullEdges, TetrahedronAndDegenerateInputs) {
  EXPECT_EQ(HullEdges(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}).size(),
            6u);
  // A point inside the hull has no edges.
  const Edges with_inner = HullEdges(
      std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.1, 0.1, 0.1}});
  EXPECT_EQ(with_inner.size(), 6u);
  EXPECT_TRUE(std::none_of(with_inner.begin(), with_inner.end(),
                           [](const auto& e) { return e[0] == 4 || e[1] == 4; }));
  EXPECT_TRUE(HullEdges(std::vector<glm::dvec3>{}).empty());
  EXPECT_TRUE(HullEdges(std::vector<glm::dvec3>{{1, 2, 3}}).empty());
}

// The default Kobito's hulls (config/default/kobito.toml): every vertex is a corner of a solid,
// on at least three edges.
TEST(HullEdges, DefaultKobitoShapesAreSolids) {
  auto character = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
  ASSERT_TRUE(character) << character.error().message();
  for (const ConvexShapeDef* shape : {&character->floor_contact, &character->can_contact}) {
    const Edges edges = HullEdges(shape->points_m);
    std::vector<int> degree(shape->points_m.size(), 0);
    for (const auto& [a, b] : edges) ++degree[size_t(a)], ++degree[size_t(b)];
    for (size_t i = 0; i < degree.size(); ++i) EXPECT_GE(degree[i], 3) << "vertex " << i;
  }
}

}  // namespace
}  // namespace kobito::window
