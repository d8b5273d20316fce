// `kobito calibrate display`: which monitor, fullscreen, rotation, mirroring and mapping the
// Kobito Window shows the camera image with, a homography fitted to point pairs, and the blink
// test's camera-to-display latency; saved as the site file's [display] table
// (docs/calibration.md, "Display").
#include <fmt/format.h>

#include <chrono>
#include <optional>

#include "commands.hpp"
#include "kobito/calibration/display_calibration.hpp"
#include "kobito/config/display_calibration_def.hpp"
#include "kobito/runtime/device_calibration/blink_test.hpp"
#include "kobito/runtime/installation.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;
namespace tr = kobito::tracking;

struct DisplayArgs {
  std::string site;
  std::string config;
  bool list_monitors = false;
  std::optional<int> monitor;
  std::optional<bool> fullscreen;
  std::optional<int> rotation_deg;
  std::optional<std::string> mirror, mapping;
  std::string points;
  bool latency = false;
  std::string camera = "/dev/video0";
  std::optional<int> blinks;  // unset: display_calibration.toml's
};

constexpr auto& kMirrors = DisplayMapping::kMirrorNames;
constexpr auto& kMappings = DisplayMapping::kFillNames;

template <class Enum>
std::optional<Enum> Parse(std::span<const std::string_view> names, const std::string& s) {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == s) return static_cast<Enum>(i);
  }
  return std::nullopt;
}

void PrintMonitors(const std::vector<window::MonitorInfo>& monitors) {
  fmt::print("monitor  name                      mode\n");
  for (const window::MonitorInfo& m : monitors)
    fmt::print("{:7}  {:24}  {}x{} @ {} Hz{}\n", m.index, m.name, m.mode_px.x, m.mode_px.y,
               m.refresh_hz, m.primary ? "  (primary)" : "");
}

int RunDisplay(const DisplayArgs& args) {
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito calibrate display: {}\n", what);
    return code;
  };
  if (args.list_monitors) {
    auto monitors = window::ListMonitors();
    if (!monitors) return fail(kExitFailure, monitors.error().message());
    PrintMonitors(*monitors);
    return kExitOk;
  }
  if (args.site.empty()) return fail(kExitBadInput, "--site FILE is required");
  auto site = cal::LoadSiteCalibration(args.site, {});
  if (!site) return fail(kExitBadInput, site.error().message());
  DisplayCalibration d = site->display;
  DisplayMapping& mapping = d.mapping;

  // What is not given stays as the site file has it.
  if (args.monitor) d.monitor = *args.monitor;
  if (args.fullscreen) d.fullscreen = *args.fullscreen;
  if (args.rotation_deg) {
    if (*args.rotation_deg % 90 != 0 || *args.rotation_deg < 0 || *args.rotation_deg > 270)
      return fail(kExitBadInput,
                  fmt::format("--rotation {}: expected 0, 90, 180 or 270", *args.rotation_deg));
    mapping.rotation_deg = *args.rotation_deg;
  }
  if (args.mirror) {
    auto m = Parse<DisplayMapping::Mirror>(kMirrors, *args.mirror);
    if (!m)
      return fail(kExitBadInput,
                  fmt::format("--mirror {}: expected none, horizontal or vertical", *args.mirror));
    mapping.mirror = *m;
  }
  if (args.mapping) {
    auto m = Parse<DisplayMapping::Fill>(kMappings, *args.mapping);
    if (!m)
      return fail(kExitBadInput,
                  fmt::format("--mapping {}: expected fit, crop or homography", *args.mapping));
    mapping.fill = *m;
  } else if (!args.points.empty()) {
    mapping.fill = DisplayMapping::Fill::kHomography;
  }
  if (mapping.fill == DisplayMapping::Fill::kHomography) {
    if (args.rotation_deg.value_or(0) != 0 || args.mirror.value_or("none") != "none")
      return fail(kExitBadInput,
                  "--rotation and --mirror do not apply to a homography: it holds the screen's "
                  "turn and flip itself (give the points as the screen shows them)");
    mapping.rotation_deg = 0, mapping.mirror = DisplayMapping::Mirror::kNone;
    if (!args.points.empty()) {
      auto pairs = LoadPointPairs(args.points);
      if (!pairs) return fail(kExitBadInput, pairs.error().message());
      auto fit = cal::FitScreenHomography(*pairs, args.points);
      if (!fit) return fail(kExitBadInput, fit.error().message());
      fmt::print("homography through {} point pairs of {}: RMS {:.2f} px\n", pairs->size(),
                 args.points, fit->rms_px);
      for (size_t i = 0; i < pairs->size(); ++i)
        fmt::print(
            "  line {:3}: camera ({:.1f}, {:.1f}) -> screen ({:.1f}, {:.1f}), off by "
            "{:.2f} px\n",
            (*pairs)[i].line, (*pairs)[i].camera_px.x, (*pairs)[i].camera_px.y,
            (*pairs)[i].screen_px.x, (*pairs)[i].screen_px.y, fit->residual_px[i]);
      mapping.screen_from_image = fit->screen_from_image;
    } else if (site->display.mapping.fill != DisplayMapping::Fill::kHomography) {
      return fail(kExitBadInput,
                  "--mapping homography needs --points FILE (docs/calibration.md, "
                  "\"Display\")");
    }
  } else if (!args.points.empty()) {
    return fail(kExitBadInput, "--points is for --mapping homography");
  }

  auto monitors = window::ListMonitors();
  if (!monitors) return fail(kExitFailure, monitors.error().message());
  if (d.monitor >= int(monitors->size())) {
    PrintMonitors(*monitors);
    return fail(kExitBadInput,
                fmt::format("--monitor {}: {} monitor(s) connected", d.monitor, monitors->size()));
  }
  const window::MonitorInfo& monitor = (*monitors)[size_t(d.monitor)];

  int blinks = 0;  // flips the blink test measured
  if (args.latency) {
    if (args.blinks && (*args.blinks < 3 || *args.blinks > 1000))
      return fail(kExitBadInput, fmt::format("--blinks {}: expected 3..1000", *args.blinks));
    auto inst = LoadInstallation(args.config);
    if (!inst) return fail(kExitBadInput, inst.error().message());
    auto blink_def = LoadBlinkTestDef(DefaultDisplayCalibrationFile());
    if (!blink_def) return fail(kExitBadInput, blink_def.error().message());
    auto settings = window::LoadWindowSettings(inst->def.data.window);
    if (!settings) return fail(kExitBadInput, settings.error().message());
    ApplyDisplay(d, *settings);
    settings->title = "Kobito blink test";
    auto window = window::KobitoWindow::Create(*settings, site->camera, inst->sim.animation.model,
                                               inst->table_top_m(), window::Presentation::kVisible);
    if (!window) return fail(kExitFailure, window.error().message());
    const bool device = args.camera.starts_with("/dev/");
    auto source =
        device ? tr::OpenV4l2Source(args.camera, site->camera, {}, tr::SystemV4l2Device())
               : tr::OpenFileSource(args.camera, site->camera, inst->tracking.image_folder_fps);
    if (!source) return fail(kExitFailure, source.error().message());
    blinks = blink_def->blinks = args.blinks.value_or(blink_def->blinks);
    const std::string patch = fmt::format(
        "monitor {} ({}, the whole picture flashing black and white)", d.monitor, monitor.name);
    auto steady = [] {
      return StampNs(std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::steady_clock::now().time_since_epoch())
                         .count());
    };
    fmt::print("blink test: {} flips on monitor {}, camera {}\n", blink_def->blinks, d.monitor,
               args.camera);
    auto blink = MeasureBlinkLatency(*window, {site->camera.width_px, site->camera.height_px},
                                     **source, steady, *blink_def, patch);
    if (!blink)
      return fail(kExitFailure,
                  fmt::format("{}: {}: nothing saved", args.camera, blink.error().message()));
    fmt::print(
        "latency over {} flips: median {:.1f} ms ({:.2f} frames), p90 {:.1f} ms ({:.2f} frames); "
        "camera frame interval {:.2f} ms; the screen seen in {} of {} image cells\n",
        blink->latency_ms.size(), blink->median_ms, blink->median_frames, blink->p90_ms,
        blink->p90_frames, blink->frame_ms, blink->screen_cells, blink->cells);
    d.latency_ms = blink->median_ms;
  }

  const std::string how = fmt::format(
      "kobito calibrate display: monitor {} ({} {}x{}){}", d.monitor, monitor.name,
      monitor.mode_px.x, monitor.mode_px.y,
      args.latency ? fmt::format(", blink test {} flips on {}", blinks, args.camera) : "");
  if (auto saved = cal::SaveDisplaySection(args.site, d, how); !saved)
    return fail(kExitFailure, saved.error().message());
  fmt::print(
      "saved [display] to {}: monitor {}, {}, rotation {} deg, mirror {}, mapping {}, latency {}\n",
      args.site, d.monitor, d.fullscreen ? "fullscreen" : "windowed", mapping.rotation_deg,
      kMirrors[size_t(mapping.mirror)], kMappings[size_t(mapping.fill)],
      d.latency_ms ? fmt::format("{:.1f} ms", *d.latency_ms) : std::string("not measured"));
  return kExitOk;
}

}  // namespace

void AddCalibrateDisplayCommand(CLI::App& calibrate, int& exit_code) {
  auto args = std::make_shared<DisplayArgs>();
  CLI::App* cmd = calibrate.add_subcommand(
      "display", "Set how the Kobito Window shows the camera image and measure its latency");
  cmd->add_option("--site", args->site,
                  "Site calibration file (TOML): its [display] table is written, the rest kept");
  cmd->add_flag("--list-monitors", args->list_monitors, "List the connected monitors and exit");
  cmd->add_option("--monitor", args->monitor, "Monitor index (see --list-monitors)")
      ->check(CLI::Range(0, 63));  // as the site file's [display] monitor
  cmd->add_option("--fullscreen", args->fullscreen, "true: fullscreen on the monitor");
  cmd->add_option("--rotation", args->rotation_deg, "0, 90, 180, 270: the image turned clockwise");
  cmd->add_option("--mirror", args->mirror, "none, horizontal (left-right) or vertical");
  cmd->add_option("--mapping", args->mapping, "fit (letterbox), crop (fill) or homography");
  cmd->add_option("--points", args->points,
                  "homography: point pairs, one a line: camera_x camera_y screen_x screen_y");
  cmd->add_flag("--latency", args->latency, "Run the blink test and save latency_ms");
  cmd->add_option("--camera", args->camera,
                  "blink test: the V4L2 camera filming the screen (or a video or image folder)")
      ->capture_default_str();
  cmd->add_option("--blinks", args->blinks,
                  "blink test: flips measured (default: calibration/display_calibration.toml)");
  AddConfigOption(*cmd, args->config);
  cmd->callback([args, &exit_code] { exit_code = RunDisplay(*args); });
}

}  // namespace kobito::runtime
