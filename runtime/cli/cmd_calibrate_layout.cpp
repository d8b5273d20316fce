// `kobito calibrate layout`: every tag's pose on the can or the table from a short capture (a tag
// track, a folder of images or a video, or the synthetic scene) by bundle adjustment; prints
// per-tag residuals and changes from the nominal layout and writes a layout file tracking reads.
#include <fmt/format.h>

#include <chrono>

#include "commands.hpp"
#include "kobito/calibration/layout_calibration.hpp"
#include "kobito/calibration/site_calibration.hpp"
#include "kobito/calibration/synthetic_capture.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/config/layout_def.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/tag_track.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;
namespace tr = kobito::tracking;

struct LayoutArgs {
  std::string object;
  std::string source;
  std::string out;
  std::string config;
  std::string site;
  std::string synthetic_truth;
  int reference = -1;  // -1: the can's frame by the fit of all tags, the table's by its plane
  int frames = 0;      // synthetic views; 0: layout.toml's
  bool force = false;  // replace an existing --out
  bool accept_large_changes = false;
};

std::string TodayText() {
  const std::chrono::year_month_day d(
      std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now()));
  return fmt::format("{:04}-{:02}-{:02}", int(d.year()), unsigned(d.month()), unsigned(d.day()));
}

TagLayout& ObjectLayout(tr::TrackingConfig& def, const std::string& object) {
  return object == "can" ? def.can : def.table;
}

// The capture's detections, and the models (camera, nominal layouts) that go with it: a track's
// recorded ones, else the config's; then the site calibration's, if given.
struct Capture {
  std::vector<cal::CaptureFrame> frames;
  std::optional<TagLayout> truth;  // synthetic: the layout rendered
};

Result<Capture> ReadCapture(const LayoutArgs& args, const std::filesystem::path& config,
                            const WorldDef& world, const SyntheticCaptureDef& synthetic,
                            tr::TrackingConfig& def) {
  Capture capture;
  const std::filesystem::path source = args.source;
  std::optional<tr::TagTrack> track;
  if (args.source != "synthetic" && source.extension() == ".ktt") {
    auto read = tr::ReadTagTrack(source);
    if (!read) return std::unexpected(read.error());
    if (read->warning) fmt::print(stderr, "kobito calibrate layout: warning: {}\n", *read->warning);
    auto recorded = tr::WithRecordedModels(def, read->header);
    if (!recorded) return std::unexpected(recorded.error());
    def = std::move(*recorded);
    track = std::move(*read);
  }
  if (!args.site.empty()) {
    auto site = cal::LoadSiteCalibration(args.site, {});
    if (!site) return std::unexpected(site.error());
    for (const std::string& w : site->warnings)
      fmt::print(stderr, "kobito calibrate layout: warning: {}\n", w);
    if (auto applied = cal::ApplyTo(*site, def); !applied) return std::unexpected(applied.error());
  }
  const glm::dvec2 table_top{world.table_size_m.x, world.table_size_m.z};
  if (track) {
    for (const tr::TagTrackFrame& f : track->frames) {
      if (f.width_px != def.camera.width_px || f.height_px != def.camera.height_px)
        return Fail(args.source, fmt::format("frame {} is {}x{} but the camera model is {}x{}",
                                             f.frame, f.width_px, f.height_px, def.camera.width_px,
                                             def.camera.height_px));
      capture.frames.push_back({f.frame, f.detections});
    }
  } else if (args.source == "synthetic") {
    tr::TrackingConfig scene = def;
    if (!args.synthetic_truth.empty()) {
      auto truth = tr::LoadTagLayout(args.synthetic_truth);
      if (!truth) return std::unexpected(truth.error());
      for (const TagPlacement& t : ObjectLayout(def, args.object).tags)
        if (!truth->Find(t.id))
          return Fail(args.synthetic_truth,
                      fmt::format("tag {} of the nominal {} layout is missing", t.id, args.object));
      ObjectLayout(scene, args.object) = std::move(*truth);
      if (auto ok = tr::CheckLayouts(scene, args.synthetic_truth); !ok)
        return std::unexpected(ok.error());
    }
    capture.truth = ObjectLayout(scene, args.object);
    auto look = LoadSyntheticSceneDef(SyntheticSceneFile(config));
    if (!look) return std::unexpected(look.error());
    SyntheticCaptureDef motion = synthetic;
    if (args.frames > 0) motion.frames = args.frames;
    const auto views = cal::CaptureMotion(
        args.object == "can" ? cal::CaptureObject::kCan : cal::CaptureObject::kTable, motion,
        table_top);
    auto frames = cal::RenderCapture(scene, look->look, table_top, views);
    if (!frames) return std::unexpected(frames.error());
    capture.frames = std::move(*frames);
  } else {
    auto opened =
        tr::OpenFileSource(source, def.camera, def.image_folder_fps);  // stamps unused by the solve
    if (!opened) return std::unexpected(opened.error());
    auto detector = tr::TagDetector::Create(def.detector);
    if (!detector) return std::unexpected(detector.error());
    tr::Frame frame;
    for (;;) {
      auto status = (*opened)->Next(frame);
      if (!status) return std::unexpected(status.error());
      if (*status == tr::SourceStatus::kEnd) break;
      if (*status == tr::SourceStatus::kFrame)
        capture.frames.push_back({frame.index, detector->Detect(frame.image)});
    }
  }
  return capture;
}

void PrintReport(const cal::LayoutCalibration& r, const cal::LayoutProblem& problem, bool table) {
  fmt::print("{} layout: {} of {} frames used, {}, RMS {:.3f} px\n", r.layout.name, r.frames_used,
             r.frames_total,
             problem.frame == cal::ObjectFrame::kNominalFit
                 ? fmt::format("frame fitted onto all {} nominal tags", problem.nominal.tags.size())
                 : fmt::format("reference tag {}", problem.reference_id),
             r.rms_px);
  fmt::print("  tag  views  rms px  max px  moved mm  turned deg{}\n",
             table ? "  off-plane mm" : "");
  for (const cal::TagReport& t : r.tags)
    fmt::print("  {:3}  {:5}  {:6.3f}  {:6.3f}  {:8.2f}  {:10.2f}{}\n", t.id, t.views, t.rms_px,
               t.max_px, t.moved_mm, t.turned_deg,
               table ? fmt::format("  {:12.2f}", t.off_plane_mm) : "");
}

int RunCalibrateLayout(const LayoutArgs& args) {
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito calibrate layout: {}\n", what);
    return code;
  };
  const OutputFile outputs[] = {{"--out", args.out}};
  if (auto ok = CheckOutputFiles(outputs, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  const std::filesystem::path data = DefaultDataDir();
  auto loaded = LoadTrackingConfig(args.config);
  if (!loaded) return fail(kExitBadInput, loaded.error().message());
  const std::filesystem::path& config = loaded->file;
  const WorldDef& world = loaded->world;
  tr::TrackingConfig& def = loaded->def;
  auto settings = LoadLayoutCalibrationDef(DefaultLayoutCalibrationFile());
  if (!settings) return fail(kExitBadInput, settings.error().message());
  auto capture = ReadCapture(args, config, world, settings->synthetic, def);
  if (!capture) return fail(kExitBadInput, capture.error().message());

  cal::LayoutProblem problem;
  problem.camera = def.camera;
  problem.pose = def.pose;
  problem.nominal = ObjectLayout(def, args.object);
  problem.reference_id = args.reference >= 0 ? args.reference : problem.nominal.tags.front().id;
  problem.frame = args.object == "table" ? cal::ObjectFrame::kTablePlane
                  : args.reference >= 0  ? cal::ObjectFrame::kReferenceTag
                                         : cal::ObjectFrame::kNominalFit;
  auto result = cal::CalibrateLayout(problem, capture->frames, settings->solver);
  if (!result) return fail(kExitBadInput, result.error().message());
  PrintReport(*result, problem, args.object == "table");
  for (const cal::TagReport& t : result->tags)
    if (t.suspect)
      fmt::print(stderr,
                 "kobito calibrate layout: warning: tag {} fits its detections only to {:.2f} px "
                 "RMS (more than {:.2f}): is it flat, firmly stuck and the right size?\n",
                 t.id, t.rms_px, settings->solver.warn_tag_rms_px);
  if (capture->truth) {
    // The truth in the frame the calibration defines (for the can by default: fitted onto the
    // nominal layout, as the measurement is).
    auto truth_layout = cal::InObjectFrame(problem, *capture->truth);
    if (!truth_layout) return fail(kExitBadInput, truth_layout.error().message());
    double mm = 0, deg = 0;
    for (const TagPlacement& t : result->layout.tags) {
      const TagPlacement* truth = truth_layout->Find(t.id);
      mm = std::max(mm, 1000 * glm::length(t.T_object_tag.p - truth->T_object_tag.p));
      deg = std::max(deg, glm::degrees(tr::AngleBetween(t.T_object_tag.q, truth->T_object_tag.q)));
    }
    fmt::print("vs the synthetic truth: every tag within {:.3f} mm and {:.3f} deg\n", mm, deg);
  }
  if (auto plausible = cal::CheckMeasuredLayout(
          *result, problem.nominal,
          args.object == "can" ? std::optional(world.can_size_m) : std::nullopt, settings->checks);
      !plausible) {
    if (!args.accept_large_changes)
      return fail(kExitBadInput, fmt::format("{}. Nothing written: check the layout and the "
                                             "config, or pass --accept-large-changes to write it",
                                             plausible.error().message()));
    fmt::print(stderr, "kobito calibrate layout: warning: {} (written: --accept-large-changes)\n",
               plausible.error().message());
  }

  const std::string frame =
      args.object == "table"
          ? "The table frame: the tags' fitted plane is the table top (y up); in it the tags are\n"
            "fitted onto the nominal layout's, which places the origin and the axes."
      : problem.frame == cal::ObjectFrame::kNominalFit
          ? std::string(
                "The can frame: the tags' corners rigidly fitted onto the nominal "
                "layout's (least squares).")
          : fmt::format("The can frame: reference tag {} kept at its nominal pose.",
                        problem.reference_id);
  const std::string header = fmt::format(
      "Tags on the {}, measured by `kobito calibrate layout` on {}\nfrom {} of {} frames of {}.\n"
      "{}\nTag frame: x right, y down the printed tag, z into the surface.\nPer tag: views, RMS "
      "corner residual, change from the nominal layout.",
      args.object, TodayText(), result->frames_used, result->frames_total, args.source, frame);
  if (auto written =
          WriteFileAtomically(args.out, cal::LayoutToml(*result, header), "the layout file");
      !written)
    return fail(kExitFailure, written.error().message());
  fmt::print("wrote {}\n", args.out);
  return kExitOk;
}

}  // namespace

void AddCalibrateLayoutCommand(CLI::App& calibrate, int& exit_code) {
  auto args = std::make_shared<LayoutArgs>();
  CLI::App* cmd = calibrate.add_subcommand(
      "layout",
      "measure the tag layout of the can or the table from a capture (docs/calibration.md)");
  cmd->add_option("--object", args->object, "can | table")
      ->required()
      ->check(CLI::IsMember({"can", "table"}));
  cmd->add_option("--source", args->source,
                  "TRACK.ktt (kobito track --record) | IMAGE_FOLDER | VIDEO | synthetic")
      ->required();
  cmd->add_option("--out", args->out, "the layout file to write (TOML, as tracking reads it)")
      ->required();
  cmd->add_option("--config", args->config,
                  "tracking.toml: camera, nominal layouts, detector (default: the data folder's)");
  cmd->add_option("--site", args->site,
                  "site calibration whose camera and layouts to use instead of the config's");
  cmd->add_option("--reference", args->reference,
                  "can: id of the tag whose nominal pose defines the can frame (default: the "
                  "best rigid fit of all tags onto the nominal layout)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--accept-large-changes", args->accept_large_changes,
                "write the layout even if a tag moved or turned beyond layout.toml's [checks] or "
                "the can's opposite faces measure other than its edge");
  cmd->add_option("--frames", args->frames, "synthetic: number of views (default: layout.toml's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--synthetic-truth", args->synthetic_truth,
                  "synthetic: the layout the rendered object really has (default: the nominal)");
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunCalibrateLayout(*args); });
}

}  // namespace kobito::runtime
