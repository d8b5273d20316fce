// `kobito keyframes check FILE` and `kobito keyframes eval FILE --at x,z,tx,tz`: a designer's
// tools for keyframe-set files (shared/METHOD.md, "Keyframe space"; docs in animation/).
#include <fmt/format.h>

#include <algorithm>
#include <numbers>

#include "commands.hpp"
#include "kobito/animation/keyframe_set.hpp"

namespace kobito::runtime {
namespace {

using animation::kAxisCount;
using animation::kAxisNames;

struct KeyframesArgs {
  std::string file;
  std::vector<double> at;  // x, z in cycles; theta_x, theta_z in degrees
};

Result<animation::KeyframeSetFile> Load(const std::string& file) {
  auto loaded = animation::LoadKeyframeSetFile(file);
  if (!loaded) fmt::print(stderr, "kobito keyframes: {}\n", loaded.error().message());
  return loaded;
}

int Check(const KeyframesArgs& args) {
  auto f = Load(args.file);
  if (!f) return kExitBadInput;
  const animation::KeyframeSet& set = f->set;
  fmt::print("{}: set '{}' is valid: {} keyframes, {} joints\n", args.file, set.name(),
             set.keyframe_count(), set.joint_count());
  fmt::print("axes, outermost first:\n");
  for (int a : set.axes()) {
    const animation::AxisDef& axis = f->space.axes[a];
    std::vector<double> coords;
    for (size_t i = 0; i < set.keyframe_count(); ++i)
      if (auto c = set.keyframe_at(i)[a]) coords.push_back(*c / axis.file_scale);
    std::ranges::sort(coords);
    const auto [first, last] = std::ranges::unique(coords);
    coords.erase(first, last);
    fmt::print("  {:<8} [{:g}, {:g}] {}, {}; keyframes at {:g}\n", kAxisNames[a],
               axis.min / axis.file_scale, axis.max / axis.file_scale, axis.unit,
               axis.wrap ? "wrapping" : "clamped", fmt::join(coords, ", "));
  }
  if (set.stride_m() > 0) fmt::print("stride {:g} m per gait cycle\n", set.stride_m());
  fmt::print("joints turn at most {:.2f} rad per unit of K (x, z in cycles, angles in radians)\n",
             set.lipschitz_rad());
  return kExitOk;
}

int Eval(const KeyframesArgs& args) {
  auto f = Load(args.file);
  if (!f) return kExitBadInput;
  constexpr double kDeg = std::numbers::pi / 180.0;
  animation::KPoint k{args.at[0], args.at[1], args.at[2] * kDeg, args.at[3] * kDeg};
  animation::Pose pose = animation::RestPose(f->model.skeleton);
  if (!animation::EvaluateJob{.set = &f->set, .at = k, .out = &pose}.Run()) {
    fmt::print(stderr, "kobito keyframes: --at: coordinates must be finite numbers\n");
    return kExitBadInput;
  }
  fmt::print("set '{}' at x = {:g}, z = {:g}, theta_x = {:g} deg, theta_z = {:g} deg\n",
             f->set.name(), args.at[0], args.at[1], args.at[2], args.at[3]);
  fmt::print("root_m {:9.5f} {:9.5f} {:9.5f}\n", pose.root_m.x, pose.root_m.y, pose.root_m.z);
  fmt::print("{:<12} {:>9} {:>9} {:>9} {:>9} {:>10}\n", "joint", "w", "x", "y", "z", "angle_deg");
  const animation::Skeleton& s = f->model.skeleton;
  for (size_t j = 0; j < s.size(); ++j) {
    const glm::dquat& q = pose.local_rotations[j];
    fmt::print("{:<12} {:9.5f} {:9.5f} {:9.5f} {:9.5f} {:10.2f}\n", s.names[j], q.w, q.x, q.y, q.z,
               animation::AngleBetween(q, s.rest_rotations[j]) / kDeg);
  }
  return kExitOk;
}

}  // namespace

void AddKeyframesCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<KeyframesArgs>();
  CLI::App* cmd = app.add_subcommand("keyframes", "Check or evaluate a keyframe-set file");
  cmd->require_subcommand(1);
  CLI::App* check = cmd->add_subcommand("check", "Validate a set; print its axes and keyframes");
  check->add_option("FILE", args->file, "Keyframe-set file (.toml)")->required();
  check->callback([args, &exit_code] { exit_code = Check(*args); });
  CLI::App* eval = cmd->add_subcommand("eval", "Print the pose a set gives at a point of K");
  eval->add_option("FILE", args->file, "Keyframe-set file (.toml)")->required();
  eval->add_option("--at", args->at, "x,z,theta_x,theta_z (gait phases in cycles, angles in deg)")
      ->delimiter(',')
      ->expected(kAxisCount)
      ->required();
  eval->callback([args, &exit_code] { exit_code = Eval(*args); });
}

}  // namespace kobito::runtime
