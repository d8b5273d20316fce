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
#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/propdrive/libusb_transport.hpp"
#include "kobito/propdrive/sim_bus.hpp"
#include "kobito/runtime/partial_file.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracker.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;
namespace tr = kobito::tracking;

constexpr StampNs kMs = 1'000'000;
constexpr StampNs kStepNs = 2 * kMs;  // the calibration's loop: targets, drive, stage
constexpr double kConnectS = 3.0;     // the device must answer within this
constexpr double kApproachM = 0.015;  // each point is approached from this far off, both sides
constexpr double kRestM = 2e-4, kRestMS = 2e-3;  // the stage is at rest at its point

struct ActuatorArgs {
  std::string device = "sim";
  std::string grid;  // NxM; empty: actuator_calibration.toml's
  std::string out;
  std::string camera = "/dev/video0";
  std::string sim_mount = "0,0,0";  // degrees, metres, metres (the simulated device's truth)
  bool force = false;               // replace an [actuator] section --out already has
};

// A stage and a camera: the simulated device with the synthetic camera, or the real ones.
class Rig {
 public:
  virtual ~Rig() = default;
  virtual StampNs Now() const = 0;
  // One turn of the loop: kStepNs of time pass.
  virtual void Advance() = 0;
  // The next camera frame (the simulated one shows where the simulated can is now).
  virtual Result<const tr::Frame*> NextFrame() = 0;
  PropDrive& drive() { return *drive_; }

 protected:
  // The device must answer within kConnectS.
  Result<void> WaitConnected(const PropDriveSettings& s) {
    const StampNs until = Now() + StampNs(kConnectS * 1e9);
    while (drive_->Status().state != PropDriveState::kConnected) {
      if (Now() > until)
        return Fail(fmt::format("prop drive {:04x}:{:04x}{}", s.vid, s.pid,
                                s.serial.empty() ? "" : " serial " + s.serial),
                    fmt::format("no device answered within {:.0f} s ({}): is the stage plugged "
                                "in and powered?",
                                kConnectS, StateName(drive_->Status().state)));
      Advance();
    }
    return {};
  }

  std::unique_ptr<PropDrive> drive_;
};

class SimRig final : public Rig {
 public:
  static Result<std::unique_ptr<SimRig>> Create(const PropDriveConfig& config,
                                                const Workspace& workspace, const WorldDef& world,
                                                const StageTransform& mount,
                                                const std::filesystem::path& data) {
    auto rig = std::unique_ptr<SimRig>(new SimRig);
    const std::filesystem::path tracking_toml = data / "tracking" / "tracking.toml";
    auto def = tr::LoadTrackingDef(tracking_toml, world.can_size_m);
    if (!def) return std::unexpected(def.error());
    auto scene = tr::LoadSyntheticSceneDef(tracking_toml.parent_path() / "synthetic.toml");
    if (!scene) return std::unexpected(scene.error());
    auto renderer =
        tr::SceneRenderer::Create(*def, scene->look, {world.table_size_m.x, world.table_size_m.z});
    if (!renderer) return std::unexpected(renderer.error());
    rig->renderer_ = std::make_unique<tr::SceneRenderer>(std::move(*renderer));
    rig->T_table_camera_ = tr::LookAt(scene->motion.eye_m, scene->motion.target_m);
    rig->can_edge_m_ = world.can_size_m;
    SimDeviceDef device = config.sim;
    device.T_table_stage = mount;
    SimBusOptions options;
    options.clock = [r = rig.get()] { return r->now_; };
    rig->bus_ = std::make_unique<SimPropBus>(device, world.can_mass_kg, options);
    auto drive = PropDrive::Start(config.drive, workspace, StageTransform{}, rig->bus_->Transport(),
                                  PropDrive::Threading::kCallerSteps, StderrPropLog());
    if (!drive) return std::unexpected(drive.error());
    rig->drive_ = std::move(*drive);
    if (auto connected = rig->WaitConnected(config.drive); !connected)
      return std::unexpected(connected.error());
    return rig;
  }

  // The drive talks to the bus, whose clock is this rig's: it goes first.
  ~SimRig() override { drive_.reset(); }
  StampNs Now() const override { return now_; }
  void Advance() override {
    now_ += kStepNs;
    drive_->Step(now_);
  }
  Result<const tr::Frame*> NextFrame() override {
    const SimCan can = bus_->can();
    const tr::SceneTruth truth{.T_table_camera = T_table_camera_,
                               .T_table_can = {{can.p_xz_m.x, can_edge_m_ / 2, can.p_xz_m.y},
                                               glm::angleAxis(can.yaw_rad, glm::dvec3(0, 1, 0))}};
    frame_.image = renderer_->Render(truth, std::uint64_t(frame_.index) + 1);
    frame_.stamp_ns = now_;
    ++frame_.index;
    return &frame_;
  }

 private:
  SimRig() = default;
  StampNs now_ = 1'000 * kMs;
  std::unique_ptr<tr::SceneRenderer> renderer_;
  Pose T_table_camera_;
  double can_edge_m_ = 0;
  std::unique_ptr<SimPropBus> bus_;
  tr::Frame frame_;
};

StampNs SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class UsbRig final : public Rig {
 public:
  // The drive first: without a device there is nothing to calibrate, whatever the camera.
  static Result<std::unique_ptr<UsbRig>> Create(const PropDriveConfig& config,
                                                const Workspace& workspace,
                                                const tr::TrackingDef& tracking,
                                                const std::string& camera) {
    auto rig = std::unique_ptr<UsbRig>(new UsbRig);
    auto transport = OpenLibusbTransport();
    if (!transport) return std::unexpected(transport.error());
    PropDriveSettings settings = config.drive;
    settings.enabled = true;
    auto drive = PropDrive::Start(settings, workspace, StageTransform{}, std::move(*transport),
                                  PropDrive::Threading::kOwnThread, StderrPropLog());
    if (!drive) return std::unexpected(drive.error());
    rig->drive_ = std::move(*drive);
    if (auto connected = rig->WaitConnected(settings); !connected)
      return std::unexpected(connected.error());
    auto source = tr::OpenV4l2Source(camera, tracking.camera, {}, tr::SystemV4l2Device());
    if (!source) return std::unexpected(source.error());
    rig->source_ = std::move(*source);
    return rig;
  }

  StampNs Now() const override { return SteadyNs(); }
  void Advance() override { std::this_thread::sleep_for(std::chrono::nanoseconds(kStepNs)); }
  Result<const tr::Frame*> NextFrame() override {
    for (;;) {
      auto status = source_->Next(frame_);
      if (!status) return std::unexpected(status.error());
      if (*status == tr::SourceStatus::kFrame) return &frame_;
      if (*status == tr::SourceStatus::kEnd) return Fail("camera", "the camera stopped");
    }
  }

 private:
  UsbRig() = default;
  std::unique_ptr<tr::FrameSource> source_;
  tr::Frame frame_;
};

// Carries the can to `p_stage_m` and waits until the stage has been at rest there for `settle_s`.
// Returns where the stage says it is.
Result<glm::dvec2> MoveTo(Rig& rig, glm::dvec2 p_stage_m, const cal::ActuatorCalibrationDef& def) {
  const StampNs start = rig.Now();
  std::optional<StampNs> rest_since;
  for (;;) {
    rig.drive().SetTarget({.p_xz_m = p_stage_m, .magnet = true});
    rig.Advance();
    const PropTelemetry t = rig.drive().LatestTelemetry();
    if (rig.drive().Status().state != PropDriveState::kConnected)
      return Fail("prop drive", "the device was lost during the calibration");
    if (t.faults != 0)
      return Fail("prop drive", fmt::format("the device reports faults 0x{:04x}", t.faults));
    const bool rest = t.valid && t.magnet_on && glm::length(t.stage_p_xz_m - p_stage_m) < kRestM &&
                      glm::length(t.stage_v_xz_m_s) < kRestMS;
    if (!rest)
      rest_since.reset();
    else if (!rest_since)
      rest_since = rig.Now();
    if (rest_since && double(rig.Now() - *rest_since) * 1e-9 >= def.settle_s) return t.stage_p_xz_m;
    if (double(rig.Now() - start) * 1e-9 > def.move_timeout_s)
      return Fail("prop drive",
                  fmt::format("the stage did not reach ({:.3f}, {:.3f}) m within {:.0f} s",
                              p_stage_m.x, p_stage_m.y, def.move_timeout_s));
  }
}

// The can's mean position on the table over def.frames frames taken after `since_ns`, the stage
// held at `p_stage_m`.
Result<glm::dvec2> Observe(Rig& rig, glm::dvec2 p_stage_m, tr::TagDetector& detector,
                           tr::Tracker& tracker, StampNs since_ns,
                           const cal::ActuatorCalibrationDef& def) {
  std::vector<tr::TagDetection> found;
  glm::dvec2 sum(0.0);
  int seen = 0, missed = 0;
  while (seen < def.frames) {
    rig.drive().SetTarget({.p_xz_m = p_stage_m, .magnet = true});
    auto frame = rig.NextFrame();
    if (!frame) return std::unexpected(frame.error());
    const tr::TrackOutput& out = tr::TrackFrame(detector, tracker, **frame, found);
    if ((*frame)->stamp_ns < since_ns) continue;
    if (out.T_table_can_measured) {
      sum += glm::dvec2(out.T_table_can_measured->p.x, out.T_table_can_measured->p.z);
      ++seen;
    } else if (++missed > def.max_missed_frames) {
      return Fail("camera", fmt::format("{} frames without {}: is the can on the magnet and in "
                                        "the camera's view?",
                                        missed, out.camera_known ? "the can" : "the table tags"));
    }
  }
  return sum / double(seen);
}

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
  if (!args.force && cal::HasSiteSection(args.out, "actuator"))
    return fail(kExitBadInput, fmt::format("--out {}: already has an [actuator] section; use "
                                           "--force to replace it",
                                           args.out));
  const std::filesystem::path data = DefaultDataDir();
  auto def = cal::LoadActuatorCalibrationDef(data / "calibration" / "actuator_calibration.toml");
  if (!def) return fail(kExitBadInput, def.error().message());
  if (!args.grid.empty()) {
    auto grid = ParseGrid(args.grid);
    if (!grid)
      return fail(kExitBadInput, fmt::format("--grid {}: expected NxM, 2..20 each", args.grid));
    std::tie(def->grid_x, def->grid_y) = *grid;
  }
  auto world = LoadWorldDef(data / "world.toml");
  if (!world) return fail(kExitBadInput, world.error().message());
  auto config = LoadPropDriveConfig(data / "prop_drive.toml");
  if (!config) return fail(kExitBadInput, config.error().message());
  auto workspace = WorkspaceFromTable(world->table_size_m, config->drive.margin_m);
  if (!workspace) return fail(kExitBadInput, workspace.error().message());
  auto tracking = tr::LoadTrackingDef(data / "tracking" / "tracking.toml", world->can_size_m);
  if (!tracking) return fail(kExitBadInput, tracking.error().message());

  std::optional<StageTransform> mount;
  std::unique_ptr<Rig> rig;
  if (args.device == "sim") {
    mount = ParseMount(args.sim_mount);
    if (!mount)
      return fail(kExitBadInput, fmt::format("--sim-mount {}: expected DEG,X,Z (degrees within "
                                             "180, metres within 0.2)",
                                             args.sim_mount));
    auto created = SimRig::Create(*config, *workspace, *world, *mount, data);
    if (!created) return fail(kExitBadInput, created.error().message());
    rig = std::move(*created);
  } else if (args.device == "usb") {
    auto created = UsbRig::Create(*config, *workspace, *tracking, args.camera);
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
        auto before = MoveTo(*rig, target + side * glm::dvec2(kApproachM), *def);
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
