// METHOD.md constraint 2: the character stays inside its rigid body. Every keyframe pose of every
// set, expressed in the body frame at its point of K (the body shape does not move with the
// tilt), keeps every vertex of the Kobito's mesh inside the rigid body: the convex hull of its
// two collision shapes in kobito.toml (floor contact and can contact), grown by kToleranceM
// along each face normal.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "kobito/animation/animator.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/kobito_def.hpp"

namespace kobito::animation {
namespace {

// 5 mm, 6% of the 85 mm body: mostly the toes of the stepping foot, which reach past the floor
// hull's narrow (+-5 mm) bottom edge, and the pushing hands at its front face.
constexpr double kToleranceM = 0.005;

struct Plane {
  glm::dvec3 n;  // outward unit normal
  double d;      // n . p <= d inside
};

// Face planes of the convex hull of `points` (brute force; the hulls have under 20 points).
std::vector<Plane> HullPlanes(const std::vector<glm::dvec3>& points) {
  std::vector<Plane> planes;
  const size_t n = points.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t k = j + 1; k < n; ++k) {
        glm::dvec3 normal = glm::cross(points[j] - points[i], points[k] - points[i]);
        if (glm::length(normal) < 1e-12) continue;
        normal = glm::normalize(normal);
        bool above = false, below = false;
        for (const glm::dvec3& p : points) {
          const double s = glm::dot(p - points[i], normal);
          above |= s > 1e-9;
          below |= s < -1e-9;
        }
        if (above && below) continue;
        if (above) normal = -normal;
        planes.push_back({normal, glm::dot(normal, points[i])});
      }
  return planes;
}

TEST(Containment, EveryKeyframePoseStaysInsideTheRigidBody) {
  auto body = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
  ASSERT_TRUE(body) << body.error().message();
  auto anim = LoadCharacterAnimation(DefaultDataDir(), "kobito");
  ASSERT_TRUE(anim) << anim.error().message();
  std::vector<glm::dvec3> points = body->floor_contact.points_m;
  points.insert(points.end(), body->can_contact.points_m.begin(), body->can_contact.points_m.end());
  const std::vector<Plane> hull = HullPlanes(points);
  ASSERT_GE(hull.size(), 4u);
  const Skeleton& skeleton = anim->model.skeleton;
  std::vector<glm::dmat4> T(skeleton.size());
  double worst_all = 0.0;
  for (const KeyframeSet& set : anim->sets) {
    double worst = 0.0;
    std::string where;
    for (size_t i = 0; i < set.keyframe_count(); ++i) {
      BodyTransforms(skeleton, set.keyframe_pose(i), T);
      for (size_t j = 0; j < skeleton.size(); ++j)
        for (const glm::dvec3& v : anim->model.meshes[j].positions_m) {
          const glm::dvec3 p(T[j] * glm::dvec4(v, 1.0));
          for (const Plane& h : hull) {
            const double out = glm::dot(h.n, p) - h.d;
            if (out > worst)
              worst = out, where = fmt::format("keyframe {}, {}", i, skeleton.names[j]);
          }
        }
    }
    std::printf("  %-11s sticks out of the rigid body by at most %.1f mm (%s)\n",
                set.name().c_str(), worst * 1e3, where.empty() ? "nowhere" : where.c_str());
    EXPECT_LE(worst, kToleranceM) << set.name() << ": " << where;
    worst_all = std::max(worst_all, worst);
  }
  std::printf("  tolerance %.1f mm; worst %.1f mm\n", kToleranceM * 1e3, worst_all * 1e3);
}

}  // namespace
}  // namespace kobito::animation
