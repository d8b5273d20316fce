// An apriltag_ros tags.yaml written from a layout of this project, for the import tests. The
// conversion is done here with rotation matrices, independently of the importer's quaternions:
// apriltag_ros's tag frame has the same x (right) and the opposite y (up the printed tag) and z
// (out of it, towards the viewer) as this project's (y down, z into the surface).
#pragma once

#include <fmt/format.h>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <string>

#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

inline std::string AprilTagRosYaml(const TagLayout& layout, const std::string& bundle) {
  std::string entries;
  for (const TagPlacement& t : layout.tags) {
    glm::dmat3 R = glm::mat3_cast(t.T_object_tag.q);  // columns: the tag's axes in the object
    R[1] = -R[1];
    R[2] = -R[2];
    const glm::dquat q = glm::quat_cast(R);
    const glm::dvec3& p = t.T_object_tag.p;
    entries += fmt::format(
        "          {{id: {}, size: {:.17g}, x: {:.17g}, y: {:.17g}, z: {:.17g}, qw: {:.17g}, qx: "
        "{:.17g}, qy: {:.17g}, qz: {:.17g}}},\n",
        t.id, t.size_m, p.x, p.y, p.z, q.w, q.x, q.y, q.z);
  }
  return fmt::format(R"(# # Definitions of tags to detect (apriltag_ros config/tags.yaml)
standalone_tags:
  [
    {{id: 100, size: 0.05}},
  ]
tag_bundles:
  [
    {{
      name: '{}',
      layout:
        [
{}        ]
    }}
  ]
)",
                     bundle, entries);
}

}  // namespace kobito::tracking
