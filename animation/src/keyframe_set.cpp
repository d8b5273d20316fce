#include "kobito/animation/keyframe_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "kobito/config/reader.hpp"

namespace kobito::animation {
namespace {

constexpr double kUnitTolerance = 1e-6;  // |q| - 1 allowed in a keyframe quaternion
// A keyframe space's axis bounds and keyframe coordinates, in their file units (degrees or
// cycles): beyond a full turn either way is a typo.
constexpr Range kAxisValue{.min = -360.0, .max = 360.0};

int AxisByName(std::string_view name) {
  for (int a = 0; a < kAxisCount; ++a)
    if (name == kAxisNames[a]) return a;
  return -1;
}

std::string AxisList() { return fmt::format("{}", fmt::join(kAxisNames, ", ")); }

// "theta_x = 45" in the file's unit.
std::string Coord(const AxisDef& axis, int a, double k) {
  return fmt::format("{} = {:g}", kAxisNames[a], k / axis.file_scale);
}

// Euler angles in degrees about x, then y, then z (R = Rz Ry Rx) as a quaternion.
glm::dquat FromEulerDeg(double x, double y, double z) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return glm::angleAxis(z * kDeg, glm::dvec3(0, 0, 1)) *
         glm::angleAxis(y * kDeg, glm::dvec3(0, 1, 0)) *
         glm::angleAxis(x * kDeg, glm::dvec3(1, 0, 0));
}

}  // namespace

Result<KeyframeSpace> LoadKeyframeSpace(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  KeyframeSpace space;
  space.model_file = file.parent_path() / root.String("model");
  std::array<bool, kAxisCount> seen{};
  for (TableReader t : root.TableArray("axis")) {
    const std::string name = t.Choice("name", {kAxisNames.begin(), kAxisNames.end()});
    const std::string unit = t.Choice("unit", {"cycle", "deg"});
    const double lo = t.Number("min", kAxisValue), hi = t.Number("max", kAxisValue);
    const bool wrap = t.Bool("wrap");
    if (!t.ok()) break;
    const int a = AxisByName(name);
    if (seen[a]) t.Error("name", fmt::format("axis '{}' is defined twice", name));
    if (!(hi > lo)) t.Error("max", fmt::format("must be greater than min ({:g})", lo));
    seen[a] = true;
    const double scale = unit == "deg" ? std::numbers::pi / 180.0 : 1.0;
    space.axes[a] = {
        .min = lo * scale, .max = hi * scale, .wrap = wrap, .unit = unit, .file_scale = scale};
  }
  for (int a = 0; a < kAxisCount && root.ok(); ++a)
    if (!seen[a])
      root.Error({}, fmt::format("axis '{}' is not defined (the space needs {})", kAxisNames[a],
                                 AxisList()));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return space;
}

// Builds the tree of a KeyframeSet from its raw keyframes; see the header for the rules.
class SetBuilder {
 public:
  SetBuilder(const RawKeyframeSet& raw, const KeyframeSpace& space, KeyframeSet& out)
      : raw_(raw), space_(space), out_(out) {}

  // The tree over keyframes `members`, searching for its axis from set axis `from` on;
  // returns an Entry::child value.
  Result<int> Build(const std::vector<int>& members, size_t from) {
    size_t level = from;
    auto gives = [&](int m, int a) { return raw_.keyframes[m].at[a].has_value(); };
    while (level < raw_.axes.size() &&
           std::ranges::none_of(members, [&](int m) { return gives(m, raw_.axes[level]); }))
      ++level;
    if (level == raw_.axes.size()) {
      if (members.size() > 1)
        return Fail(raw_.keyframes[members[1]].where,
                    fmt::format("{}: duplicate coordinates: keyframe {} is at the same point",
                                Who(members[1]), members[0]));
      return ~members[0];
    }
    const int a = raw_.axes[level];
    const AxisDef& axis = space_.axes[a];
    std::vector<std::pair<double, std::vector<int>>> groups;
    for (int m : members) {
      if (!gives(m, a)) {
        const int other = *std::ranges::find_if(members, [&](int o) { return gives(o, a); });
        return Fail(raw_.keyframes[m].where,
                    fmt::format("{}: gives no {} coordinate, but keyframe {} at the same point "
                                "along the outer axes does; only a keyframe alone at its point "
                                "can hold along {}",
                                Who(m), kAxisNames[a], other, kAxisNames[a]));
      }
      const double v = *raw_.keyframes[m].at[a];
      if (groups.empty() || v > groups.back().first) {
        groups.push_back({v, {m}});
      } else if (v == groups.back().first) {
        groups.back().second.push_back(m);
      } else {
        return Fail(raw_.keyframes[m].where,
                    fmt::format("{}: unsorted coordinates: {} comes after {}; list keyframes in "
                                "increasing order along each axis",
                                Who(m), Coord(axis, a, v), Coord(axis, a, groups.back().first)));
      }
    }
    if (axis.wrap && groups.size() > 1 &&
        groups.back().first - groups.front().first >= axis.max - axis.min - 1e-12) {
      const int m = groups.back().second.front();
      return Fail(raw_.keyframes[m].where,
                  fmt::format("{}: duplicate coordinates: {} and {} are the same point on the "
                              "wrapping axis {}",
                              Who(m), Coord(axis, a, groups.back().first),
                              Coord(axis, a, groups.front().first), kAxisNames[a]));
    }
    std::vector<KeyframeSet::Entry> entries;
    for (const auto& [coord, group] : groups) {
      auto child = Build(group, level + 1);
      if (!child) return child;
      entries.push_back({coord, *child});
    }
    out_.nodes_.push_back(
        {a, static_cast<int>(out_.entries_.size()), static_cast<int>(entries.size())});
    out_.entries_.insert(out_.entries_.end(), entries.begin(), entries.end());
    return static_cast<int>(out_.nodes_.size()) - 1;
  }

  // The bound documented at KeyframeSet::lipschitz_rad, over the built tree.
  double Lipschitz() const {
    const size_t joints = out_.joint_count_;
    std::vector<double> rate2(joints * kAxisCount, 0.0);  // per joint and axis: (chord / gap)^2
    std::vector<double> min_dot(joints, 1.0);
    auto quat = [&](int leaf, size_t j) {
      const double* d = &out_.leaf_data_[leaf * (3 + 4 * joints) + 3 + 4 * j];
      return glm::dquat(d[0], d[1], d[2], d[3]);
    };
    for (const KeyframeSet::Node& n : out_.nodes_) {
      const AxisDef& axis = space_.axes[n.axis];
      const int pairs = axis.wrap ? n.count : n.count - 1;
      for (int p = 0; n.count > 1 && p < pairs; ++p) {
        const KeyframeSet::Entry& lo = out_.entries_[n.first + p];
        const KeyframeSet::Entry& hi = out_.entries_[n.first + (p + 1) % n.count];
        const double gap =
            p + 1 < n.count ? hi.coord - lo.coord : hi.coord + axis.max - axis.min - lo.coord;
        for (int a : Leaves(lo.child))
          for (int b : Leaves(hi.child))
            for (size_t j = 0; j < joints; ++j) {
              const glm::dquat d = quat(a, j) - quat(b, j);
              double& r = rate2[j * kAxisCount + n.axis];
              r = std::max(r, glm::dot(d, d) / (gap * gap));
            }
      }
    }
    for (size_t a = 0; a < out_.coords_.size(); ++a)
      for (size_t b = 0; b < a; ++b)
        for (size_t j = 0; j < joints; ++j)
          min_dot[j] = std::min(
              min_dot[j], glm::dot(quat(static_cast<int>(a), j), quat(static_cast<int>(b), j)));
    double bound = 0.0;
    for (size_t j = 0; j < joints; ++j) {
      double sum = 0.0;
      for (int a = 0; a < kAxisCount; ++a) sum += rate2[j * kAxisCount + a];
      // Rotation angle = 2 x the unit quaternion's arc; the arc moves at most |ds| / |s|.
      bound = std::max(bound, 2.0 * std::sqrt(sum) / std::sqrt(min_dot[j]));
    }
    return bound;
  }

  std::string Who(int m) const { return fmt::format("set '{}', keyframe {}", raw_.name, m); }

 private:
  // The keyframes under an Entry::child.
  std::vector<int> Leaves(int child) const {
    if (child < 0) return {~child};
    std::vector<int> out;
    const KeyframeSet::Node& n = out_.nodes_[child];
    for (int e = n.first; e < n.first + n.count; ++e)
      for (int leaf : Leaves(out_.entries_[e].child)) out.push_back(leaf);
    return out;
  }

  const RawKeyframeSet& raw_;
  const KeyframeSpace& space_;
  KeyframeSet& out_;
};

Result<KeyframeSet> BuildKeyframeSet(const RawKeyframeSet& raw, const KeyframeSpace& space,
                                     const Skeleton& skeleton) {
  KeyframeSet set;
  set.name_ = raw.name;
  set.stride_m_ = raw.stride_m;
  set.turn_radius_m_ = raw.turn_radius_m;
  set.axes_ = raw.axes;
  set.joint_count_ = skeleton.size();
  set.space_axes_ = space.axes;
  SetBuilder builder(raw, space, set);
  if (raw.keyframes.empty())
    return Fail(raw.where, fmt::format("set '{}' has no keyframes", raw.name));
  for (size_t i = 0; i < raw.axes.size(); ++i) {
    if (raw.axes[i] < 0 || raw.axes[i] >= kAxisCount)
      return Fail(raw.where,
                  fmt::format("set '{}': unknown axis (expected {})", raw.name, AxisList()));
    if (std::ranges::count(raw.axes, raw.axes[i]) > 1)
      return Fail(raw.where, fmt::format("set '{}': axis {} is listed twice", raw.name,
                                         kAxisNames[raw.axes[i]]));
  }
  const bool gait = std::ranges::any_of(raw.axes, [](int a) { return a == kX || a == kZ; });
  if (gait && !(raw.stride_m > 0.0))
    return Fail(raw.where,
                fmt::format("set '{}': a set along x or z needs a stride > 0", raw.name));

  const size_t joints = skeleton.size();
  const size_t stride = 3 + 4 * joints;
  set.leaf_data_.resize(raw.keyframes.size() * stride);
  for (size_t i = 0; i < raw.keyframes.size(); ++i) {
    const RawKeyframe& k = raw.keyframes[i];
    const std::string who = builder.Who(static_cast<int>(i));
    for (int a = 0; a < kAxisCount; ++a) {
      if (!k.at[a]) continue;
      const AxisDef& axis = space.axes[a];
      if (std::ranges::find(raw.axes, a) == raw.axes.end())
        return Fail(k.where, fmt::format("{}: placed along {}, which is not one of the set's axes",
                                         who, kAxisNames[a]));
      if (!(*k.at[a] >= axis.min && *k.at[a] <= axis.max))
        return Fail(k.where, fmt::format("{}: {} is outside the axis range [{:g}, {:g}] {}", who,
                                         Coord(axis, a, *k.at[a]), axis.min / axis.file_scale,
                                         axis.max / axis.file_scale, axis.unit));
    }
    Pose pose = RestPose(skeleton);
    if (k.root_m) {
      if (!std::isfinite(k.root_m->x + k.root_m->y + k.root_m->z))
        return Fail(k.where, fmt::format("{}: root_m is not finite", who));
      pose.root_m = *k.root_m;
    }
    for (const auto& [joint, q] : k.rotations) {
      const int j = skeleton.Find(joint);
      if (j < 0) return Fail(k.where, fmt::format("{}: unknown joint '{}'", who, joint));
      const double norm = std::sqrt(glm::dot(q, q));
      if (!std::isfinite(norm))
        return Fail(k.where, fmt::format("{}: joint '{}': quaternion is not finite", who, joint));
      if (std::abs(norm - 1.0) > kUnitTolerance)
        return Fail(k.where,
                    fmt::format("{}: joint '{}': quaternion must have unit norm (got {:.9f})", who,
                                joint, norm));
      pose.local_rotations[j] = q / norm;
    }
    double* d = &set.leaf_data_[i * stride];
    d[0] = pose.root_m.x, d[1] = pose.root_m.y, d[2] = pose.root_m.z;
    for (size_t j = 0; j < joints; ++j) {
      // One hemisphere per joint: that of its rest rotation.
      glm::dquat q = pose.local_rotations[j];
      if (glm::dot(q, skeleton.rest_rotations[j]) < 0.0) q = -q;
      d[3 + 4 * j] = q.w, d[4 + 4 * j] = q.x, d[5 + 4 * j] = q.y, d[6 + 4 * j] = q.z;
    }
    set.coords_.push_back(k.at);
  }
  // Rotations 180 degrees apart have no shortest blend: refuse them rather than flip mid-blend.
  for (size_t j = 0; j < joints; ++j)
    for (size_t i = 0; i < raw.keyframes.size(); ++i)
      for (size_t o = 0; o < i; ++o) {
        const double* a = &set.leaf_data_[i * stride + 3 + 4 * j];
        const double* b = &set.leaf_data_[o * stride + 3 + 4 * j];
        if (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] <= 1e-3)
          return Fail(raw.keyframes[i].where,
                      fmt::format("{}: joint '{}' is turned 180 degrees or more from its rotation "
                                  "in keyframe {}; a set cannot blend between them",
                                  builder.Who(static_cast<int>(i)), skeleton.names[j], o));
      }
  std::vector<int> all(raw.keyframes.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  auto root = builder.Build(all, 0);
  if (!root) return std::unexpected(root.error());
  set.root_ = *root;
  set.lipschitz_rad_ = builder.Lipschitz();
  return set;
}

Pose KeyframeSet::keyframe_pose(size_t i) const {
  const double* d = &leaf_data_[i * (3 + 4 * joint_count_)];
  Pose pose{.root_m = {d[0], d[1], d[2]}, .local_rotations = {}};
  for (size_t j = 0; j < joint_count_; ++j)
    pose.local_rotations.emplace_back(d[3 + 4 * j], d[4 + 4 * j], d[5 + 4 * j], d[6 + 4 * j]);
  return pose;
}

namespace {

// Reads a parsed set file (from LoadToml or ParseToml) named `file` and builds it.
Result<KeyframeSet> ReadKeyframeSet(Result<TomlFile> doc, const std::filesystem::path& file,
                                    const std::filesystem::path& space_file,
                                    const KeyframeSpace& space, const Skeleton& skeleton) {
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  RawKeyframeSet raw;
  raw.name = root.String("name");
  raw.where = file.string();
  const std::filesystem::path named_space = file.parent_path() / root.String("space");
  std::error_code ec;
  if (root.ok() && !std::filesystem::equivalent(named_space, space_file, ec))
    root.Error("space", fmt::format("this set is for space '{}', not '{}'", named_space.string(),
                                    space_file.string()));
  for (const std::string& name : root.StringList("axes")) {
    const int a = AxisByName(name);
    if (a < 0) root.Error("axes", fmt::format("unknown axis '{}' (expected {})", name, AxisList()));
    raw.axes.push_back(a);
  }
  if (std::ranges::any_of(raw.axes, [](int a) { return a == kX || a == kZ; })) {
    raw.stride_m = root.Number("stride_m", {.min = 0.0, .max = 1.0, .min_open = true});
    raw.turn_radius_m = root.NumberOr("turn_radius_m", 0.0, Between(0.0, 1.0));
  }
  // Poses may come from a glTF file's animations (e.g. exported from Blender).
  std::optional<GltfAnimations> gltf;
  if (root.Has("gltf")) {
    auto loaded = GltfAnimations::Load(file.parent_path() / root.String("gltf"));
    if (!loaded) return std::unexpected(loaded.error());
    gltf = std::move(*loaded);
  }
  for (TableReader t : root.TableArray("keyframe")) {
    RawKeyframe k;
    k.where = t.Where();  // "file:line: keyframe[i]": keep "file:line", the message names the rest
    k.where.resize(std::min(k.where.size(), k.where.find(": ", file.string().size())));
    if (t.Has("at")) {
      TableReader at = t.Table("at");
      for (const std::string& key : at.Keys()) {
        const int a = AxisByName(key);
        if (a < 0) {
          at.Error(key, fmt::format("unknown axis (expected {})", AxisList()));
          break;
        }
        k.at[a] = at.Number(key, kAxisValue) * space.axes[a].file_scale;
      }
    }
    if (t.Has("root_m")) k.root_m = t.Vec3("root_m", Between(-1.0, 1.0));  // m, body frame
    if (t.Has("joints")) {
      TableReader joints = t.Table("joints");
      for (const std::string& name : joints.Keys()) {
        auto v = joints.NumberList(name, Between(-1.0, 1.0));
        if (joints.ok() && v.size() != 4)
          joints.Error(
              name, fmt::format("expected a quaternion [w, x, y, z], found {} numbers", v.size()));
        if (!joints.ok()) break;
        k.rotations.emplace_back(name, glm::dquat(v[0], v[1], v[2], v[3]));
      }
    }
    if (t.Has("joints_deg")) {
      TableReader joints = t.Table("joints_deg");
      for (const std::string& name : joints.Keys()) {
        auto v = joints.NumberList(name, Between(-360.0, 360.0));
        if (joints.ok() && v.size() != 3)
          joints.Error(name, fmt::format("expected angles [x, y, z] in degrees, found {} numbers",
                                         v.size()));
        if (!joints.ok()) break;
        if (std::ranges::any_of(k.rotations, [&](const auto& r) { return r.first == name; }))
          joints.Error(name, "joint is given in both joints and joints_deg");
        k.rotations.emplace_back(name, FromEulerDeg(v[0], v[1], v[2]));
      }
    }
    if (t.Has("from_gltf") && root.ok()) {
      TableReader from = t.Table("from_gltf");
      const std::string animation = from.String("animation");
      const double time_s = from.Number("time_s", Between(0.0, 1e5));
      if (!gltf) from.Error({}, "from_gltf needs the set's `gltf` file");
      if (!from.ok()) break;
      auto sample = gltf->At(animation, time_s);
      if (!sample)
        return Fail(k.where, fmt::format("set '{}', keyframe {}: {}", raw.name,
                                         raw.keyframes.size(), sample.error().message()));
      // Joints the keyframe gives itself win over the sampled ones: the builder keeps the last.
      k.rotations.insert(k.rotations.begin(), sample->rotations.begin(), sample->rotations.end());
      for (const auto& [node, p] : sample->translations)
        if (!k.root_m && skeleton.size() > 0 && node == skeleton.names[0]) k.root_m = p;
    }
    raw.keyframes.push_back(std::move(k));
  }
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return BuildKeyframeSet(raw, space, skeleton);
}

}  // namespace

Result<KeyframeSet> LoadKeyframeSet(const std::filesystem::path& file,
                                    const std::filesystem::path& space_file,
                                    const KeyframeSpace& space, const Skeleton& skeleton) {
  return ReadKeyframeSet(LoadToml(file), file, space_file, space, skeleton);
}

Result<KeyframeSet> ParseKeyframeSet(std::string_view text, const std::filesystem::path& name,
                                     const std::filesystem::path& space_file,
                                     const KeyframeSpace& space, const Skeleton& skeleton) {
  return ReadKeyframeSet(ParseToml(text, name), name, space_file, space, skeleton);
}

Result<KeyframeSetFile> LoadKeyframeSetFile(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  const std::filesystem::path space_file = file.parent_path() / root.String("space");
  if (!root.ok()) return std::unexpected(*doc->Finish());
  auto space = LoadKeyframeSpace(space_file);
  if (!space) return std::unexpected(space.error());
  auto model = LoadModel(space->model_file);
  if (!model) return std::unexpected(model.error());
  auto set = LoadKeyframeSet(file, space_file, *space, model->skeleton);
  if (!set) return std::unexpected(set.error());
  return KeyframeSetFile{std::move(*space), std::move(*model), std::move(*set)};
}

bool EvaluateJob::Validate() const {
  if (!set || !out || out->local_rotations.size() != set->joint_count_) return false;
  return std::ranges::all_of(at, [](double v) { return std::isfinite(v); });
}

bool EvaluateJob::Run() const {
  if (!Validate()) return false;
  constexpr int kMaxLeaves = 1 << kAxisCount;  // two children per level, one level per axis
  std::array<int, kMaxLeaves> leaf;
  std::array<double, kMaxLeaves> weight;
  int leaves = 0;
  const KeyframeSet& s = *set;

  // Depth-first over the (at most kAxisCount deep) tree; children of weight 0 are skipped.
  auto visit = [&](auto&& self, int child, double w) -> void {
    if (child < 0) {
      assert(leaves < kMaxLeaves);
      leaf[leaves] = ~child, weight[leaves] = w, ++leaves;
      return;
    }
    const KeyframeSet::Node& n = s.nodes_[child];
    const KeyframeSet::Entry* e = &s.entries_[n.first];
    if (n.count == 1) return self(self, e[0].child, w);
    const AxisDef& axis = s.space_axes_[n.axis];
    double u = at[n.axis];
    int lo = 0, hi = 0;
    double t = 0.0, c_hi = 0.0;
    if (axis.wrap) {
      const double period = axis.max - axis.min;
      const double turns = std::floor((u - e[0].coord) / period);
      if (turns != 0.0) u -= turns * period;  // u untouched inside [c0, c0 + P): exact keyframes
      if (u >= e[0].coord + period) u = e[0].coord;  // rounding of the reduction
    } else {
      u = std::clamp(u, e[0].coord, e[n.count - 1].coord);
    }
    if (u >= e[n.count - 1].coord) {
      lo = n.count - 1;  // past the last coordinate: the wrap gap (or the clamped end)
      hi = 0;
      c_hi = axis.wrap ? e[0].coord + (axis.max - axis.min) : e[lo].coord;
    } else {
      while (e[lo + 1].coord <= u) ++lo;
      hi = lo + 1;
      c_hi = e[hi].coord;
    }
    t = c_hi > e[lo].coord ? (u - e[lo].coord) / (c_hi - e[lo].coord) : 0.0;
    if (t < 1.0) self(self, e[lo].child, w * (1.0 - t));
    if (t > 0.0) self(self, e[hi].child, w * t);
  };
  visit(visit, s.root_, 1.0);

  const size_t stride = 3 + 4 * s.joint_count_;
  Pose& p = *out;
  p.root_m = glm::dvec3(0.0);
  for (glm::dquat& q : p.local_rotations) q = glm::dquat(0.0, 0.0, 0.0, 0.0);
  for (int i = 0; i < leaves; ++i) {
    const double* d = &s.leaf_data_[static_cast<size_t>(leaf[i]) * stride];
    const double w = weight[i];
    p.root_m += w * glm::dvec3(d[0], d[1], d[2]);
    for (size_t j = 0; j < s.joint_count_; ++j) {
      glm::dquat& q = p.local_rotations[j];
      const double* r = d + 3 + 4 * j;
      q.w += w * r[0], q.x += w * r[1], q.y += w * r[2], q.z += w * r[3];
    }
  }
  for (glm::dquat& q : p.local_rotations) q = glm::normalize(q);
  return true;
}

}  // namespace kobito::animation
