// `kobito calibrate camera`: camera intrinsics from a calibration board (AprilGrid or
// chessboard), from a folder of images or live from a camera (or the synthetic board camera)
// with capture guidance (on the console and, for a camera, in a window over the live frame);
// writes OpenCV FileStorage YAML that tracking.toml's `camera` can name (docs/calibration.md).
#include <fmt/chrono.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <span>

#include "commands.hpp"
#include "kobito/calibration/camera_calibration.hpp"
#include "kobito/calibration/capture_guide.hpp"
#include "kobito/calibration/image_file.hpp"
#include "kobito/calibration/synthetic_board.hpp"
#include "kobito/config/board_def.hpp"
#include "kobito/config/camera_calibration_def.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/runtime/device_calibration/live_capture.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/v4l2_source.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;
namespace tr = kobito::tracking;

struct CameraArgs {
  std::string source;
  std::string board = "aprilgrid";
  std::string out;
  std::string board_file;
  std::string config;
  std::string size = "1280x720";
  std::string save_views;
  int max_frames = 0;       // live: 0 until complete or interrupted
  int synthetic_poses = 0;  // 0: camera_calibration.toml's
  bool headless = false;    // no guide window
  bool window = false;      // the guide window even for the synthetic board camera
  bool force = false;       // replace an existing --out and saved views
};

// "N tags seen, none of the board's ids (board ids A-B, seen X-Y)" for tags of other ids.
std::string ForeignTags(std::span<const int> ids, const AprilGridDef& grid) {
  return fmt::format("{} tag{} seen, none of the board's ids (board ids {}-{}, seen {}-{})",
                     ids.size(), ids.size() == 1 ? "" : "s", grid.first_id,
                     grid.first_id + grid.TagCount() - 1, std::ranges::min(ids),
                     std::ranges::max(ids));
}

// What the detector made of one image: "140 board points (35 tags)", "no board found", ...
std::string DescribeView(const cal::BoardView& view, cal::BoardKind kind, const BoardDef& board,
                         int min_points) {
  std::string text;
  if (view.empty())
    text = view.other_ids.empty() ? "no board found" : ForeignTags(view.other_ids, board.aprilgrid);
  else if (kind == cal::BoardKind::kChessboard)
    text = fmt::format("{} corners", view.size());
  else
    text = fmt::format("{} board points ({} tags)", view.size(), view.size() / 4);
  if (view.edge_tags > 0)
    text += fmt::format(", {} tag{} at the image edge not used", view.edge_tags,
                        view.edge_tags == 1 ? "" : "s");
  if (!view.empty() && int(view.size()) < min_points)
    text += fmt::format(": fewer than {}, skipped", min_points);
  return text;
}

// Every image of the folder that shows the board, with a line per image as it is searched; all
// must have one size, which sizes `guide`.
Result<BoardCapture> CaptureFolder(const std::filesystem::path& dir, cal::BoardDetector& detector,
                                   const CameraCalibrationDef& def, const BoardDef& board,
                                   cal::BoardKind kind, std::optional<cal::CaptureGuide>& guide) {
  auto files = tr::ListImageFiles(dir);
  if (!files) return std::unexpected(files.error());
  BoardCapture c;
  for (const std::filesystem::path& file : *files) {
    auto image = cal::ReadGrayImage(file);
    if (!image) return std::unexpected(image.error());
    if (!guide) {
      c.width_px = image->width, c.height_px = image->height;
      guide.emplace(def.capture, board, kind, c.width_px, c.height_px);
    } else if (image->width != c.width_px || image->height != c.height_px) {
      return Fail(file.string(), fmt::format("the image is {}x{} but the first one is {}x{}: a "
                                             "calibration is for one camera at one size",
                                             image->width, image->height, c.width_px, c.height_px));
    }
    ++c.images;
    const cal::BoardView view = detector.Detect(*image);
    const std::string name = file.filename().string();
    fmt::print("image {}/{} {}: {}\n", c.images, files->size(), name,
               DescribeView(view, kind, board, def.solve.min_points));
    std::fflush(stdout);
    if (view.empty() && !view.other_ids.empty()) {
      ++c.foreign_images;
      c.foreign_ids.insert(c.foreign_ids.end(), view.other_ids.begin(), view.other_ids.end());
      std::ranges::sort(c.foreign_ids);
      c.foreign_ids.erase(std::ranges::unique(c.foreign_ids).begin(), c.foreign_ids.end());
    }
    if (int(view.size()) < def.solve.min_points) continue;
    guide->Add(view);
    c.names.push_back(name);
  }
  return c;
}

// The guide window for a live capture: for a camera unless --headless, for the synthetic board
// camera (a camera's stand-in in scripts and tests) only with --window. Without a display a
// camera's capture carries on with the console alone; an asked-for window that cannot open fails.
Result<std::optional<window::KobitoWindow>> OpenGuideWindow(const CameraArgs& args,
                                                            const CameraModel& size, bool camera) {
  std::optional<window::KobitoWindow> none;
  if (args.headless || !(camera || args.window)) return none;
  auto settings = window::LoadWindowSettings(DefaultDataDir() / "window.toml");
  if (!settings) return std::unexpected(settings.error());
  settings->title = "Kobito camera calibration";
  settings->fullscreen = false;
  // No Kobitos are drawn: no model, and the table only sizes their shadows.
  auto window = window::KobitoWindow::Create(*settings, size, animation::Model{}, glm::dvec2(1.0),
                                             window::Presentation::kVisible);
  if (window) return std::optional<window::KobitoWindow>(std::move(*window));
  if (args.window) return std::unexpected(window.error());
  fmt::print(stderr, "kobito calibrate camera: no guide window ({}); guidance on the console\n",
             window.error().message());
  return none;
}

std::string UtcNow() {
  return fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::time(nullptr)));
}

int RunCalibrateCamera(const CameraArgs& args) {
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito calibrate camera: {}\n", what);
    return code;
  };
  const OutputFile outputs[] = {{"--out", args.out}};
  if (auto ok = CheckOutputFiles(outputs, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  // An earlier capture's views (they are numbered from 1).
  const std::string first_view[] = {"view_001.png"};
  if (auto ok = CheckOutputFolder("--save-views", args.save_views, first_view, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  const std::filesystem::path board_file =
      args.board_file.empty() ? DefaultBoardFile() : std::filesystem::path(args.board_file);
  auto board = cal::LoadBoard(board_file);
  if (!board) return fail(kExitBadInput, board.error().message());
  auto def = LoadCameraCalibrationDef(args.config.empty() ? DefaultCameraCalibrationFile()
                                                          : std::filesystem::path(args.config));
  if (!def) return fail(kExitBadInput, def.error().message());
  const cal::BoardKind kind =
      args.board == "chessboard" ? cal::BoardKind::kChessboard : cal::BoardKind::kAprilGrid;
  const std::string board_text = cal::DescribeBoard(*board, kind);
  auto detector = cal::BoardDetector::Create(*board, kind, def->edge_margin_px);
  if (!detector) return fail(kExitBadInput, detector.error().message());
  if (!args.save_views.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.save_views, ec);
    if (ec)
      return fail(kExitBadInput,
                  fmt::format("{}: cannot create the folder: {}", args.save_views, ec.message()));
  }
  fmt::print("board: {} ({})\n", board_text, board_file.string());

  // The views: a folder, a camera or the synthetic board camera.
  std::optional<cal::CaptureGuide> guide;
  std::optional<CameraModel> truth;
  const std::string& s = args.source;
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(s, ec);
  const bool camera = s.starts_with("/dev/") || s.starts_with("v4l2:");
  if (!folder && !camera && s != "synthetic")
    return fail(kExitBadInput, fmt::format("--source: '{}' is not a folder of images, a camera "
                                           "(/dev/videoN) or 'synthetic'",
                                           s));
  if (s == "synthetic") {  // the camera the synthetic views are seen through: the truth
    auto synthetic_camera = tr::LoadCameraModel(def->synthetic.camera_file);
    if (!synthetic_camera) return fail(kExitBadInput, synthetic_camera.error().message());
    truth = *synthetic_camera;
  }
  std::optional<CameraModel> live_size;
  if (camera) {
    int w = 0, h = 0;
    if (std::sscanf(args.size.c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16)
      return fail(kExitBadInput,
                  fmt::format("--size: expected WIDTHxHEIGHT in pixels, e.g. 1280x720, not '{}'",
                              args.size));
    live_size.emplace();
    live_size->width_px = w, live_size->height_px = h;
  }
  auto capture = [&]() -> Result<BoardCapture> {
    if (folder) return CaptureFolder(s, *detector, *def, *board, kind, guide);
    CameraModel size;
    std::unique_ptr<tr::FrameSource> source;
    if (s == "synthetic") {
      size = *truth;
      const int poses = args.synthetic_poses > 0 ? args.synthetic_poses : def->synthetic.views;
      auto opened = cal::OpenSyntheticBoardSource(*board, kind, *truth, def->synthetic.look,
                                                  def->synthetic.seed, poses,
                                                  def->synthetic.frames_per_view, 0);
      if (!opened) return std::unexpected(opened.error());
      source = std::move(*opened);
      fmt::print("source: synthetic board camera, {}x{}, {} poses\n", size.width_px, size.height_px,
                 poses);
    } else {
      const std::string path = s.starts_with("v4l2:") ? s.substr(5) : s;
      auto opened = tr::OpenV4l2Source(path, *live_size, {}, tr::SystemV4l2Device());
      if (!opened) return std::unexpected(opened.error());
      source = std::move(*opened);
      size = *live_size;
      fmt::print("source: {} at {}x{} (Ctrl-C ends the capture early)\n", path, size.width_px,
                 size.height_px);
    }
    guide.emplace(def->capture, *board, kind, size.width_px, size.height_px);
    auto window = OpenGuideWindow(args, size, camera);
    if (!window) return std::unexpected(window.error());
    return CaptureLive(*source, *detector, *guide, size.width_px, size.height_px, args.max_frames,
                       args.save_views, *window ? &**window : nullptr);
  };
  auto captured = capture();
  // A folder's problems are its files'; a camera's are the device's.
  if (!captured) return fail(folder ? kExitBadInput : kExitFailure, captured.error().message());

  // What to capture next, for any failure from here on.
  const std::string where = folder ? "images" : "frames";
  if (guide->views().empty() && captured->foreign_images > 0)
    return fail(kExitBadInput,
                fmt::format("the board ({}) was not found in any of the {} {}: {} in {} of them. "
                            "Check first_id, rows and cols in the board file against the print",
                            board_text, captured->images, where,
                            ForeignTags(captured->foreign_ids, board->aprilgrid),
                            captured->foreign_images));
  if (guide->views().empty())
    return fail(kExitBadInput,
                fmt::format("the board ({}) was not found in any of the {} {}: show the printed "
                            "board whole, flat, well lit and in focus, and check that --board "
                            "matches it (aprilgrid or chessboard) and board.toml matches the "
                            "print",
                            board_text, captured->images, where));
  auto result = cal::CalibrateCamera(guide->views(), kind, captured->width_px, captured->height_px,
                                     def->solve);
  if (!result && result.error().where == cal::kBoardFileWhere)
    return fail(kExitBadInput, fmt::format("{}: {}; no calibration written", board_file.string(),
                                           result.error().what));
  if (!result) {
    const std::string missing = guide->Missing();
    return fail(kExitBadInput,
                fmt::format("{}{}; no calibration written", result.error().message(),
                            missing.empty() ? "" : fmt::format(". Capture next: {}", missing)));
  }

  const cal::CameraCalibration& r = *result;
  fmt::print("calibrated from {} views ({} points) of {} {} looked at:\n", r.used_views.size(),
             r.points, captured->images, where);
  for (size_t i = 0; i < r.used_views.size(); ++i)
    fmt::print("  {:<24} {:.3f} px\n", captured->names[size_t(r.used_views[i])], r.view_rms_px[i]);
  for (size_t i = 0; i < r.rejected_views.size(); ++i)
    fmt::print("  {:<24} {:.3f} px: rejected (more than {} x the median, or {} px)\n",
               captured->names[size_t(r.rejected_views[i])], r.rejected_rms_px[i],
               def->solve.outlier_ratio, def->solve.max_view_rms_px);
  for (const cal::RejectedTag& t : r.rejected_tags)
    fmt::print("  {:<24} tag {} dropped: {:.3f} px (more than {} x the median tag's)\n",
               captured->names[size_t(t.view)], board->aprilgrid.first_id + t.id, t.rms_px,
               def->solve.tag_outlier_ratio);
  const CameraModel& c = r.camera;
  const auto& sd = r.std_dev;
  fmt::print("RMS reprojection error {:.3f} px\n", r.rms_px);
  fmt::print(
      "fx {:.2f} ± {:.2f} px, fy {:.2f} ± {:.2f} px, cx {:.2f} ± {:.2f} px, cy {:.2f} ± "
      "{:.2f} px\n",
      c.fx_px, sd[0], c.fy_px, sd[1], c.cx_px, sd[2], c.cy_px, sd[3]);
  fmt::print(
      "k1 {:.5f} ± {:.5f}, k2 {:.5f} ± {:.5f}, p1 {:.5f} ± {:.5f}, p2 {:.5f} ± {:.5f}, "
      "k3 {:.5f} ± {:.5f}\n",
      c.distortion[0], sd[4], c.distortion[1], sd[5], c.distortion[2], sd[6], c.distortion[3],
      sd[7], c.distortion[4], sd[8]);
  if (const std::string missing = guide->Missing(); !missing.empty())
    fmt::print("coverage: still missing {}; the calibration may be poor there\n", missing);
  auto written =
      WriteFileAtomically(args.out, cal::CameraYaml(r, board_text, UtcNow()), "the camera file");
  if (!written) return fail(kExitFailure, written.error().message());
  fmt::print("wrote {} (tracking.toml: camera = \"{}\")\n", args.out,
             std::filesystem::path(args.out).filename().string());
  if (truth) {
    auto pct = [](double est, double t) { return 100 * (est - t) / t; };
    fmt::print("synthetic truth: fx {:+.3f}%, fy {:+.3f}%, cx {:+.3f}%, cy {:+.3f}%\n",
               pct(c.fx_px, truth->fx_px), pct(c.fy_px, truth->fy_px), pct(c.cx_px, truth->cx_px),
               pct(c.cy_px, truth->cy_px));
  }
  return kExitOk;
}

}  // namespace

void AddCalibrateCameraCommand(CLI::App& calibrate, int& exit_code) {
  auto args = std::make_shared<CameraArgs>();
  CLI::App* cmd = calibrate.add_subcommand(
      "camera", "camera intrinsics from a calibration board (kobito tags print --what board)");
  cmd->add_option("--source", args->source,
                  "a folder of images | /dev/videoN (live, guided) | synthetic")
      ->required();
  cmd->add_option("--board", args->board, "aprilgrid (default) | chessboard")
      ->check(CLI::IsMember({"aprilgrid", "chessboard"}));
  cmd->add_option("--out", args->out, "the OpenCV YAML file to write (e.g. camera.yaml)")
      ->required();
  cmd->add_option("--board-file", args->board_file,
                  "board.toml (default: the data folder's calibration/board.toml)");
  cmd->add_option("--config", args->config,
                  "camera_calibration.toml (default: the data folder's calibration/)");
  cmd->add_option("--size", args->size, "camera: frame size WIDTHxHEIGHT (default 1280x720)");
  cmd->add_option("--save-views", args->save_views,
                  "camera: save each captured frame as a PNG in this folder (to re-run later "
                  "with --source FOLDER)");
  cmd->add_option("--max-frames", args->max_frames,
                  "camera: stop after N frames (default: when coverage is complete, or Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--synthetic-poses", args->synthetic_poses,
                  "synthetic: number of scripted board poses (default: camera_calibration.toml)")
      ->check(CLI::NonNegativeNumber);
  CLI::Option* headless = cmd->add_flag("--headless", args->headless,
                                        "camera: guidance on the console only, no guide window");
  cmd->add_flag("--window", args->window,
                "show the guide window for the synthetic board camera too (a camera shows it "
                "unless --headless)")
      ->excludes(headless);
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunCalibrateCamera(*args); });
}

}  // namespace kobito::runtime
