// `kobito calibrate actuator`: the stage carries the can on its magnet to a grid of points, the
// camera sees where the can went, and the fitted stage->table transform goes into the site
// calibration file's [actuator] section (docs/prop-drive.md, "Calibration"). `--device sim` runs
// the simulated device seen through the synthetic camera; `--device usb` the real stage and the
// V4L2 camera.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <thread>

#include "commands.hpp"
#include "kobito/calibration/actuator_calibration.hpp"
#include "kobito/calibration/site_calibration.hpp"
#include "kobito/config/actuator_calibration_def.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/runtime/device_calibration/actuator_rig.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracker.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;
namespace tr = kobito::tracking;

struct ActuatorArgs {
  std::string device = "sim";
  std::string grid;  // NxM; empty: actuator_calibration.toml's
  std::string out;
  std::string camera = "/dev/video0";
  std::string sim_mount = "0,0,0";  // degrees, metres, metres (the simulated device's truth)
  bool force = false;               // replace an [actuator] section --out already has
};

// "3x4" -> {3, 4}.
std::optional<std::pair<int, int>> ParseGrid(const std::string& s) {
  int x = 0, y = 0;
  char sep = 0, rest = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &x, &sep, &y, &rest) != 3 || (sep != 'x' && sep != 'X'))
    return std::nullopt;
  if (x < 2 || y < 2 || x > 20 || y > 20) return std::nullopt;
  return std::pair{x, y};
}

std::optional<StageTransform> ParseMount(const std::string& s) {
  double deg = 0, x = 0, z = 0;
  char rest = 0;
  if (std::sscanf(s.c_str(), "%lf,%lf,%lf%c", &deg, &x, &z, &rest) != 3) return std::nullopt;
  if (!(std::abs(deg) <= 180 && std::abs(x) <= 0.2 && std::abs(z) <= 0.2)) return std::nullopt;
  return StageTransform::Similarity(deg * M_PI / 180, 1.0, {x, z});
}

int RunActuator(const ActuatorArgs& args) {
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito calibrate actuator: {}\n", what);
    return code;
  };
  if (args.out.empty()) return fail(kExitBadInput, "--out FILE is required");
  // The output is the file's [actuator] section: the rest of the file is kept.
  const OutputFile outputs[] = {{"--out", args.out}};
  if (auto ok = CheckOutputFiles(outputs, true); !ok)
    return fail(kExitBadInput, ok.error().message());
  auto has_section = cal::HasSiteSection(args.out, "actuator");
  if (!has_section) return fail(kExitBadInput, "--out " + has_section.error().message());
  if (!args.force && *has_section)
    return fail(kExitBadInput, fmt::format("--out {}: already has an [actuator] section; use "
                                           "--force to replace it",
                                           args.out));
  const std::filesystem::path data = DefaultDataDir();
  auto def = LoadActuatorCalibrationDef(DefaultActuatorCalibrationFile());
  if (!def) return fail(kExitBadInput, def.error().message());
  if (!args.grid.empty()) {
    auto grid = ParseGrid(args.grid);
    if (!grid)
      return fail(kExitBadInput, fmt::format("--grid {}: expected NxM, 2..20 each", args.grid));
    std::tie(def->grid_x, def->grid_y) = *grid;
  }
  auto world = LoadWorldDef(data / "world.toml");
  if (!world) return fail(kExitBadInput, world.error().message());
  auto config = LoadPropDriveDef(data / "prop_drive.toml");
  if (!config) return fail(kExitBadInput, config.error().message());
  auto workspace = propdrive::WorkspaceFromTable(world->table_size_m, config->drive.margin_m);
  if (!workspace) return fail(kExitBadInput, workspace.error().message());
  auto tracking = tr::LoadTrackingConfig(data / "tracking" / "tracking.toml", world->can_size_m);
  if (!tracking) return fail(kExitBadInput, tracking.error().message());

  std::optional<StageTransform> mount;
  std::unique_ptr<ActuatorRig> rig;
  if (args.device == "sim") {
    mount = ParseMount(args.sim_mount);
    if (!mount)
      return fail(kExitBadInput, fmt::format("--sim-mount {}: expected DEG,X,Z (degrees within "
                                             "180, metres within 0.2)",
                                             args.sim_mount));
    auto created = OpenSimActuatorRig(*config, *workspace, *world, *mount, data, *def);
    if (!created) return fail(kExitBadInput, created.error().message());
    rig = std::move(*created);
  } else if (args.device == "usb") {
    auto created = OpenUsbActuatorRig(*config, *workspace, *tracking, args.camera, *def);
    if (!created) return fail(kExitFailure, created.error().message());
    rig = std::move(*created);
  } else {
    return fail(kExitBadInput, fmt::format("--device {}: expected sim or usb", args.device));
  }
  auto detector = tr::TagDetector::Create(tracking->detector);
  if (!detector) return fail(kExitBadInput, detector.error().message());
  tr::Tracker tracker(*tracking);

  // Until calibrated the drive takes stage coordinates for table ones: the grid is laid about the
  // workspace's centre in stage coordinates.
  const glm::dvec2 centre = (workspace->min_xz_m + workspace->max_xz_m) / 2.0;
  const glm::dvec2 lo = workspace->Clamp(centre - def->grid_half_size_m);
  const glm::dvec2 hi = workspace->Clamp(centre + def->grid_half_size_m);
  std::vector<cal::StagePoint> points;
  for (int j = 0; j < def->grid_y; ++j) {
    for (int k = 0; k < def->grid_x; ++k) {
      const int i = j % 2 == 0 ? k : def->grid_x - 1 - k;
      const glm::dvec2 f(double(i) / (def->grid_x - 1), double(j) / (def->grid_y - 1));
      const glm::dvec2 target = lo + f * (hi - lo);
      // The can rests up to ~2 mm behind the magnet (friction over the magnet's stiffness), in
      // the direction it came from: each point is reached from two opposite sides and averaged.
      cal::StagePoint point{.stage_m = glm::dvec2(0.0), .table_xz_m = glm::dvec2(0.0)};
      for (double side : {-1.0, 1.0}) {
        auto before = MoveTo(*rig, target + side * glm::dvec2(def->approach_m), *def);
        auto stage = before ? MoveTo(*rig, target, *def) : before;
        if (!stage) return fail(kExitFailure, stage.error().message());
        auto seen = Observe(*rig, target, *detector, tracker, rig->Now(), *def);
        if (!seen)
          return fail(kExitFailure, fmt::format("at stage point ({:.3f}, {:.3f}) m: {}", stage->x,
                                                stage->y, seen.error().message()));
        point.stage_m += *stage / 2.0, point.table_xz_m += *seen / 2.0;
      }
      points.push_back(point);
    }
  }
  rig->drive().ClearTarget();

  auto fit = cal::FitStageTransform(points, def->fit);
  if (!fit) return fail(kExitFailure, fit.error().message());
  fmt::print("point  stage x, y (m)      can on table x, z (m)  residual (mm)\n");
  for (size_t i = 0; i < points.size(); ++i)
    fmt::print("{:5}  {:8.4f} {:8.4f}    {:8.4f} {:8.4f}      {:6.2f}{}\n", i + 1,
               points[i].stage_m.x, points[i].stage_m.y, points[i].table_xz_m.x,
               points[i].table_xz_m.y, fit->residual_m[i] * 1e3,
               fit->inlier[i] ? "" : "  dropped: the can did not follow the magnet");
  fmt::print(
      "fit: rotation {:.3f} deg, offset ({:.2f}, {:.2f}) mm, scale {:.5f}{}; RMS {:.2f} mm "
      "over {} of {} points\n",
      fit->angle_rad * 180 / M_PI, fit->T_table_stage.t.x * 1e3, fit->T_table_stage.t.y * 1e3,
      fit->scale, fit->mirrored ? ", mirrored" : "", fit->rms_m * 1e3, fit->inliers, points.size());
  if (mount) {
    double worst = 0;
    for (glm::dvec2 c : {lo, hi, glm::dvec2(lo.x, hi.y), glm::dvec2(hi.x, lo.y)})
      worst = std::max(worst, glm::length(fit->T_table_stage.ToTable(c) - mount->ToTable(c)));
    fmt::print("simulated mount: off by at most {:.2f} mm over the grid's corners\n", worst * 1e3);
  }
  if (fit->rms_m > def->max_rms_m)
    return fail(kExitFailure,
                fmt::format("the RMS residual {:.2f} mm is above {:.2f} mm "
                            "(actuator_calibration.toml fit.max_rms_m): nothing saved",
                            fit->rms_m * 1e3, def->max_rms_m * 1e3));
  const Pose T = fit->T_table_stage.ToPose(def->stage_height_m);
  auto saved = cal::SaveActuatorSection(
      args.out, T,
      fmt::format("kobito calibrate actuator --device {}: {} points, RMS {:.2f} mm", args.device,
                  fit->inliers, fit->rms_m * 1e3));
  if (!saved) return fail(kExitFailure, saved.error().message());
  fmt::print("saved [actuator] T_table_stage to {}\n", args.out);
  return kExitOk;
}

}  // namespace

void AddCalibrateActuatorCommand(CLI::App& calibrate, int& exit_code) {
  auto args = std::make_shared<ActuatorArgs>();
  CLI::App* cmd = calibrate.add_subcommand(
      "actuator", "Fit where the prop drive's stage is under the table (T_table_stage)");
  cmd->add_option("--device", args->device, "sim (simulated device, synthetic camera) or usb")
      ->capture_default_str();
  cmd->add_option("--grid", args->grid, "Grid points NxM (default: actuator_calibration.toml)");
  cmd->add_option("--out", args->out,
                  "Calibration file (TOML): its [actuator] section is written, the rest kept");
  cmd->add_option("--camera", args->camera, "usb: the V4L2 camera")->capture_default_str();
  cmd->add_option("--sim-mount", args->sim_mount,
                  "sim: the simulated stage's true mount DEG,X,Z (degrees, metres)")
      ->capture_default_str();
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunActuator(*args); });
}

}  // namespace kobito::runtime
