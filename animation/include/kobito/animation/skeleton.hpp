// Skeleton and pose of a character, in the frame of its rigid body (shared/METHOD.md, 3.3:
// "each keyframe is expressed in the rigid body's frame"). Body frame: y up, z forward, x to the
// character's left, origin on the ground between the feet; metres.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace kobito::animation {

// A joint hierarchy with its rest pose. Joints are ordered parents first: parents[i] < i, and
// joint 0 is the single root (parents[0] == -1).
struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<glm::dvec3> rest_translations_m;  // in the parent's frame; the root's: body frame
  std::vector<glm::dquat> rest_rotations;       // local, unit

  size_t size() const { return names.size(); }
  // Index of the joint called `name`, or -1.
  int Find(std::string_view name) const;
};

// A pose: where the root joint is in the body frame, and each joint's local rotation (relative
// to its parent, unit quaternions). Joint translations are the skeleton's rest translations.
// A Pose is a caller-owned buffer: make it once with RestPose() and reuse it every frame.
struct Pose {
  glm::dvec3 root_m{0.0};
  std::vector<glm::dquat> local_rotations;
};

Pose RestPose(const Skeleton& skeleton);

// out = nlerp(a, b, w) per joint with hemisphere alignment (b is negated when it lies on the
// other side of a), root positions mixed linearly; w in [0, 1]. All three poses have the same
// joint count; out may alias a or b. Does not allocate.
void BlendPoses(const Pose& a, const Pose& b, double w, Pose& out);

// The transform of each joint in the body frame (T_body_joint), parents before children.
// `out` has skeleton.size() entries. Does not allocate.
void BodyTransforms(const Skeleton& skeleton, const Pose& pose, std::span<glm::dmat4> out);

// The angle in radians between two rotations (0 to pi), independent of quaternion sign.
double AngleBetween(const glm::dquat& a, const glm::dquat& b);

}  // namespace kobito::animation
