// Keyframe spaces and keyframe sets (shared/METHOD.md, "Keyframe space"; the paper's 3.3).
//
// Kobito's keyframe space K has four axes, in this order everywhere (state log "k" included):
//   x, z      gait phase sideways and forwards, in cycles, wrapping on [0, 1)
//   theta_x   pitch in radians, wrapping on [-pi, pi]
//   theta_z   roll in radians, clamped to [-pi/2, pi/2]
// Ranges and wrapping come from the space file (config/default/keyframes/kobito_space.toml).
//
// A keyframe set is authored as the paper describes: a 1-D animation along one axis, then from
// each of its keyframes a 1-D animation along another axis. So a set is a tree of 1-D axes,
// ragged: the set lists its axes outermost first, each node of the tree spans one axis, and a
// keyframe that does not vary along the axes below it is a leaf that holds for all of them.
//
// Evaluation rule at a point k of K (EvaluateJob):
//   1. At a node along axis a with coordinates c0 < c1 < ... < cn-1, the query u = k[a] is
//      bracketed by two neighbouring coordinates ci <= u <= ci+1 with weight t = (u - ci) /
//      (ci+1 - ci) on ci+1. On a wrapping axis of period P, u is first reduced into
//      [c0, c0 + P), and a u beyond cn-1 is bracketed by cn-1 and c0 + P (the set is cyclic, so
//      there is no seam). On a clamped axis, u outside [c0, cn-1] takes the end keyframe. A node
//      with one coordinate holds it for all u.
//   2. Nested: each of the two children is evaluated the same way along its own axis; the leaf
//      weights are the products of the t and 1 - t on the path from the root (multilinear
//      interpolation, convex, at most two children per level).
//   3. The pose is the leaf weights' mix: root positions linearly, joint rotations as a normalised
//      weighted quaternion sum (nlerp). Keyframe quaternions are put in one hemisphere per joint
//      when the set is built, and the builder refuses a joint whose rotations in a set differ by
//      180 degrees or more, so the sum never cancels and the nlerp is continuous.
// Hence the pose equals the keyframe at each keyframe's coordinates and is continuous in k,
// across wrap seams included; inside a cell it is as smooth as multilinear interpolation.
#pragma once

#include <array>
#include <filesystem>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kobito/animation/model.hpp"
#include "kobito/animation/skeleton.hpp"
#include "kobito/config/error.hpp"

namespace kobito::animation {

inline constexpr int kAxisCount = 4;
enum AxisIndex : int { kX = 0, kZ = 1, kThetaX = 2, kThetaZ = 3 };
inline constexpr std::array<const char*, kAxisCount> kAxisNames = {"x", "z", "theta_x", "theta_z"};

// A point of K: x and z in cycles, theta_x and theta_z in radians, indexed by AxisIndex.
using KPoint = std::array<double, kAxisCount>;

struct AxisDef {
  double min = 0.0;  // range in K units (cycles or radians)
  double max = 0.0;
  bool wrap = false;      // wrapping axes have period max - min; max and min are the same point
  std::string unit;       // unit in files: "cycle" or "deg"
  double file_scale = 1;  // K units per file unit (pi/180 for "deg")
};

struct KeyframeSpace {
  std::array<AxisDef, kAxisCount> axes;  // by AxisIndex
  std::filesystem::path model_file;      // the character model the poses are for
};

// Reads a space file: [[axis]] tables for x, z, theta_x, theta_z and `model`, a path relative to
// the space file.
Result<KeyframeSpace> LoadKeyframeSpace(const std::filesystem::path& file);

// Editable form of a set, as read from a file or made by a tool; BuildKeyframeSet validates it.
struct RawKeyframe {
  std::array<std::optional<double>, kAxisCount> at;  // K units; nullopt: holds along that axis
  std::optional<glm::dvec3> root_m;                  // nullopt: the skeleton's rest position
  std::vector<std::pair<std::string, glm::dquat>> rotations;  // joint name, local rotation
  std::string where;  // "file:line" of the keyframe, for errors
};

struct RawKeyframeSet {
  std::string name;
  std::string where;           // the set's file, for errors
  double stride_m = 0.0;       // metres per gait cycle; 0 for a set without x or z axes
  double turn_radius_m = 0.0;  // the feet's distance from the turning axis (0: turns do not step)
  std::vector<int> axes;       // AxisIndex values, outermost first
  std::vector<RawKeyframe> keyframes;
};

// Immutable, validated, ready to evaluate.
class KeyframeSet {
 public:
  const std::string& name() const { return name_; }
  double stride_m() const { return stride_m_; }
  double turn_radius_m() const { return turn_radius_m_; }
  const std::vector<int>& axes() const { return axes_; }
  size_t joint_count() const { return joint_count_; }
  size_t keyframe_count() const { return coords_.size(); }
  // The coordinates keyframe i was placed at (nullopt where it holds), and its pose.
  const std::array<std::optional<double>, kAxisCount>& keyframe_at(size_t i) const {
    return coords_[i];
  }
  Pose keyframe_pose(size_t i) const;
  // A Lipschitz constant of the set (radians per unit of K): along any path through K, no joint's
  // rotation changes by more than this times the path's length, measured with x and z in cycles
  // and the angles in radians. From the rule above: each axis's rate is bounded by the largest
  // chord between quaternions of neighbouring subtrees over their spacing, and normalising the
  // sum at most divides by sqrt(c), c the smallest dot product between a joint's keyframes.
  double lipschitz_rad() const { return lipschitz_rad_; }

 private:
  friend Result<KeyframeSet> BuildKeyframeSet(const RawKeyframeSet&, const KeyframeSpace&,
                                              const Skeleton&);
  friend struct EvaluateJob;
  friend class SetBuilder;
  struct Node {
    int axis;   // AxisIndex
    int first;  // entries_[first, first + count)
    int count;
  };
  struct Entry {
    double coord;  // K units
    int child;     // >= 0: node index; < 0: leaf ~child
  };
  std::string name_;
  double stride_m_ = 0.0;
  double turn_radius_m_ = 0.0;
  double lipschitz_rad_ = 0.0;
  std::vector<int> axes_;
  size_t joint_count_ = 0;
  std::array<AxisDef, kAxisCount> space_axes_;
  std::vector<Node> nodes_;  // children before parents
  std::vector<Entry> entries_;
  int root_ = 0;                   // like Entry::child: a node, or the set's only keyframe
  std::vector<double> leaf_data_;  // per keyframe: root x, y, z, then w, x, y, z per joint
  std::vector<std::array<std::optional<double>, kAxisCount>> coords_;
};

// Validates and builds: errors name the keyframe ("file:line") and say what is wrong in the
// set's terms ("set 'walk', keyframe 3: ..."): no keyframes, unknown or repeated axes, a
// coordinate on an axis the set does not list or outside its range, unsorted or duplicate
// coordinates, unknown joints, non-unit or non-finite quaternions, rotations 180 degrees apart.
Result<KeyframeSet> BuildKeyframeSet(const RawKeyframeSet& raw, const KeyframeSpace& space,
                                     const Skeleton& skeleton);

// Reads a keyframe-set file against a given space and skeleton. The file's `space` must name
// the same space file as `space_file`. Format (docs/animation.md; config/default/keyframes/):
//   name, space, axes (outermost first), stride_m (sets along x or z), optional gltf (a file of
//   animations to take poses from), then [[keyframe]] tables with
//     at = { axis = coordinate, ... }       file units (cycles, degrees); omitted axes hold
//     root_m = [x, y, z]                    optional, default the skeleton's rest position
//     joints = { name = [w, x, y, z] }      local rotations as unit quaternions, and/or
//     joints_deg = { name = [x, y, z] }     as angles in degrees, R = Rz Ry Rx
//     from_gltf = { animation = "walk", time_s = 0.25 }   optional: every animated joint (and
//                                           the root joint's translation) sampled from `gltf`;
//                                           joints and root_m given in the keyframe win.
Result<KeyframeSet> LoadKeyframeSet(const std::filesystem::path& file,
                                    const std::filesystem::path& space_file,
                                    const KeyframeSpace& space, const Skeleton& skeleton);

// The same for text read as if from file `name` (tests, fuzzing): relative paths in it are
// taken from name's folder.
Result<KeyframeSet> ParseKeyframeSet(std::string_view text, const std::filesystem::path& name,
                                     const std::filesystem::path& space_file,
                                     const KeyframeSpace& space, const Skeleton& skeleton);

// A set file with everything it refers to: its space and its model (`kobito keyframes check`).
struct KeyframeSetFile {
  KeyframeSpace space;
  Model model;
  KeyframeSet set;
};
Result<KeyframeSetFile> LoadKeyframeSetFile(const std::filesystem::path& file);

// Evaluates a set at a point of K into a caller-owned pose (see the rule above). A small job in
// the ozz style: fill the fields, Run(). Does not allocate.
struct EvaluateJob {
  const KeyframeSet* set = nullptr;
  KPoint at{};          // any finite values: wrapping axes wrap, clamped axes clamp
  Pose* out = nullptr;  // sized for the set's skeleton (RestPose)

  // True when set and out are given, out has the set's joint count and `at` is finite.
  bool Validate() const;
  // Validate(), then writes *out. Returns Validate()'s result; *out is untouched on false.
  bool Run() const;
};

}  // namespace kobito::animation
