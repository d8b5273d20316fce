#include "kobito/animation/skeleton.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace kobito::animation {

int Skeleton::Find(std::string_view name) const {
  auto it = std::ranges::find(names, name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

Pose RestPose(const Skeleton& skeleton) {
  return {.root_m = skeleton.rest_translations_m.empty() ? glm::dvec3(0.0)
                                                         : skeleton.rest_translations_m[0],
          .local_rotations = skeleton.rest_rotations};
}

void BlendPoses(const Pose& a, const Pose& b, double w, Pose& out) {
  assert(a.local_rotations.size() == b.local_rotations.size());
  assert(out.local_rotations.size() == a.local_rotations.size());
  out.root_m = a.root_m + w * (b.root_m - a.root_m);
  for (size_t j = 0; j < a.local_rotations.size(); ++j) {
    const glm::dquat qa = a.local_rotations[j];
    const glm::dquat qb =
        glm::dot(qa, b.local_rotations[j]) < 0.0 ? -b.local_rotations[j] : b.local_rotations[j];
    out.local_rotations[j] = glm::normalize(qa + w * (qb - qa));
  }
}

void BodyTransforms(const Skeleton& skeleton, const Pose& pose, std::span<glm::dmat4> out) {
  assert(out.size() == skeleton.size());
  for (size_t j = 0; j < skeleton.size(); ++j) {
    const glm::dvec3 t = j == 0 ? pose.root_m : skeleton.rest_translations_m[j];
    glm::dmat4 local = glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(pose.local_rotations[j]);
    out[j] = j == 0 ? local : out[skeleton.parents[j]] * local;
  }
}

double AngleBetween(const glm::dquat& a, const glm::dquat& b) {
  // atan2 of the relative rotation's vector and scalar parts keeps small angles accurate.
  const glm::dquat r = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  return 2.0 * std::atan2(glm::length(glm::dvec3(r.x, r.y, r.z)), std::abs(r.w));
}

}  // namespace kobito::animation
