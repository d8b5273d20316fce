// `kobito calibrate check`: reads a site calibration file as `kobito run` would, validates it
// against the tracking config and, if given, the camera in use, and prints what it found.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "commands.hpp"
#include "kobito/calibration/site_calibration.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;
namespace tr = kobito::tracking;

struct CheckArgs {
  std::string file;
  std::string camera_size;  // "WxH"
  std::string camera_card;
  std::string camera_serial;
  std::string config;
};

std::string LayoutLine(const std::filesystem::path& file, const TagLayout& layout) {
  std::string ids;
  for (const TagPlacement& t : layout.tags)
    ids += fmt::format("{}{}", ids.empty() ? "" : ", ", t.id);
  return fmt::format("{}: {} tags of {} (ids {})", file.string(), layout.tags.size(), layout.family,
                     ids);
}

void Print(const cal::SiteCalibration& s) {
  using namespace std::chrono;
  const year_month_day date(s.date);
  const auto age = (floor<days>(system_clock::now()) - s.date).count();
  const CameraModel& c = s.camera;
  const DisplayCalibration& d = s.display;
  fmt::print("site calibration {}\n", s.file.string());
  fmt::print("  site: {}\n", s.site);
  fmt::print("  date: {:04}-{:02}-{:02} ({} days ago; {})\n", int(date.year()),
             unsigned(date.month()), unsigned(date.day()), age,
             s.max_age_days > 0 ? fmt::format("stale after {} days", s.max_age_days)
                                : std::string("age not checked"));
  fmt::print("  camera: card '{}', serial '{}', {}x{} px\n", s.camera_identity.card,
             s.camera_identity.serial, c.width_px, c.height_px);
  fmt::print(
      "  intrinsics ({}): fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f} px, distortion k1 {:.5g} "
      "k2 {:.5g} p1 {:.5g} p2 {:.5g} k3 {:.5g}\n",
      s.intrinsics_source, c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.distortion[0], c.distortion[1],
      c.distortion[2], c.distortion[3], c.distortion[4]);
  fmt::print("  can layout: {}\n", LayoutLine(s.can_layout_file, s.can));
  fmt::print("  table layout: {}\n", LayoutLine(s.table_layout_file, s.table));
  fmt::print("  display: monitor {}, {}, rotation {} deg, mirror {}, mapping {}, latency {}\n",
             d.monitor, d.fullscreen ? "fullscreen" : "windowed", d.mapping.rotation_deg,
             DisplayMapping::kMirrorNames[size_t(d.mapping.mirror)],
             DisplayMapping::kFillNames[size_t(d.mapping.fill)],
             d.latency_ms ? fmt::format("{:.1f} ms", *d.latency_ms) : std::string("not measured"));
  if (s.actuator) {
    const Pose& T = s.actuator->T_table_stage;
    fmt::print("  actuator: stage at [{}, {}, {}] m, q [{}, {}, {}, {}] in the table frame\n",
               T.p.x, T.p.y, T.p.z, T.q.w, T.q.x, T.q.y, T.q.z);
  } else {
    fmt::print("  actuator: none\n");
  }
}

int RunCheck(const CheckArgs& args) {
  auto fail = [](const std::string& what) {
    fmt::print(stderr, "kobito calibrate check: {}\n", what);
    return kExitBadInput;
  };
  cal::SiteExpectations expect;
  if (!args.camera_size.empty()) {
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(args.camera_size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
      return fail(
          fmt::format("--camera-size: '{}' is not WIDTHxHEIGHT (e.g. 1280x720)", args.camera_size));
    expect.camera_size_px = glm::ivec2(w, h);
  }
  if (!args.camera_card.empty())
    expect.camera = CameraIdentity{args.camera_card, args.camera_serial};
  auto site = cal::LoadSiteCalibration(args.file, expect);
  if (!site) return fail(site.error().message());
  // As `kobito run` uses it: on top of the tracking config.
  const std::filesystem::path data = DefaultDataDir();
  auto world = LoadWorldDef(data / "world.toml");
  if (!world) return fail(world.error().message());
  auto def = tr::LoadTrackingConfig(args.config.empty() ? data / "tracking" / "tracking.toml"
                                                        : std::filesystem::path(args.config),
                                    world->can_size_m);
  if (!def) return fail(def.error().message());
  if (auto applied = cal::ApplyTo(*site, *def); !applied) return fail(applied.error().message());
  Print(*site);
  for (const std::string& w : site->warnings) fmt::print("warning: {}\n", w);
  fmt::print("{}\n", site->warnings.empty()
                         ? std::string("ok")
                         : fmt::format("ok, with {} warning{}", site->warnings.size(),
                                       site->warnings.size() == 1 ? "" : "s"));
  return kExitOk;
}

}  // namespace

void AddCalibrateCheckCommand(CLI::App& calibrate, int& exit_code) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = calibrate.add_subcommand(
      "check", "validate a site calibration file and print what it holds (docs/calibration.md)");
  cmd->add_option("file", args->file, "the site calibration (TOML)")->required();
  cmd->add_option("--camera-size", args->camera_size,
                  "WIDTHxHEIGHT the camera in use delivers: must be the calibrated size");
  cmd->add_option(
      "--camera-card", args->camera_card,
      "V4L2 card name of the camera in use (v4l2-ctl --info): must be the calibrated one");
  cmd->add_option("--camera-serial", args->camera_serial,
                  "its USB serial number, with --camera-card")
      ->needs(cmd->get_option("--camera-card"));
  cmd->add_option("--config", args->config,
                  "tracking.toml the site applies to (default: the data folder's)");
  cmd->callback([args, &exit_code] { exit_code = RunCheck(*args); });
}

}  // namespace kobito::runtime
