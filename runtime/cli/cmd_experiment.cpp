// `kobito experiment forces|observe`: the paper's force experiment (shared/METHOD.md 5.1-5.2,
// docs/character-ai.md "The force experiment").
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/config/json_writer.hpp"
#include "kobito/runtime/force_experiment.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct ExperimentArgs {
  std::string out_dir;
  bool doubles = false;
  std::uint64_t seed = 0;
  std::string data_dir;
  bool no_sheets = false;
  bool force = false;  // replace existing outputs in the folder
};

std::filesystem::path DataDir(const std::string& data) {
  return data.empty() ? DefaultDataDir() : std::filesystem::path(data);
}

// A report (summary.json, observe.json) through the JSON writer, indented.
Result<void> WriteJson(const std::filesystem::path& file, const json::Json& doc) {
  const std::string name = file.filename().string();
  auto text = json::Write(doc, {.layout = json::Layout::kPretty});
  if (!text) return Fail(name + ": " + text.error().where, text.error().what);
  return WriteFileAtomically(file, *text + "\n", name);
}

// The virtual camera of a contact sheet: a pinhole of the thumbnail's size, fixed for the run,
// looking from [sheet]'s direction at the middle of the path the Kobito takes, from at least
// [sheet]'s distance and far enough to see the whole path (path_min_m .. path_max_m, feet).
struct SheetCamera {
  CameraModel model;
  Pose T_camera_table;
};

SheetCamera MakeSheetCamera(const ExperimentDef::Sheet& s, const glm::dvec3& path_min_m,
                            const glm::dvec3& path_max_m) {
  const double kBodyRadiusM = 0.06;  // a Kobito lying down reaches this far from its feet
  const glm::dvec3 centre = 0.5 * (path_min_m + path_max_m);
  const double radius = 0.5 * glm::length(path_max_m - path_min_m) + kBodyRadiusM;
  const glm::dvec3 away = s.camera_m - s.looks_at_m;
  const double half_fov = 0.5 * s.fov_deg * std::numbers::pi / 180.0;
  const double distance = std::max(glm::length(away), radius / std::sin(half_fov));
  const glm::dvec3 target = centre + glm::dvec3(0.0, s.looks_at_m.y, 0.0);
  const glm::dvec3 eye = target + glm::normalize(away) * distance;
  SheetCamera c;
  c.model.width_px = s.thumb_px.x;
  c.model.height_px = s.thumb_px.y;
  c.model.fx_px = c.model.fy_px =
      0.5 * s.thumb_px.x / std::tan(0.5 * s.fov_deg * std::numbers::pi / 180.0);
  c.model.cx_px = 0.5 * (s.thumb_px.x - 1);
  c.model.cy_px = 0.5 * (s.thumb_px.y - 1);
  // OpenCV camera axes: z towards the target, x right, y down.
  const glm::dvec3 z = glm::normalize(target - eye);
  const glm::dvec3 x = glm::normalize(glm::cross(z, glm::dvec3(0, 1, 0)));
  const glm::dvec3 y = glm::cross(z, x);
  const glm::dmat3 R_table_camera(x, y, z);
  const glm::dquat q_camera_table = glm::quat_cast(glm::transpose(R_table_camera));
  c.T_camera_table = {-(q_camera_table * eye), q_camera_table};
  return c;
}

// Draws the representative run of a pattern into one contact sheet (PNG): a frame every
// frame_every_s from the first force on, the force as an arrow on the first frame.
Result<void> DrawSheet(const SimData& data, const ExperimentDef& def, const Condition& c,
                       std::uint64_t seed, window::KobitoWindow& window, const std::string& title,
                       const std::filesystem::path& png) {
  const ExperimentDef::Sheet& s = def.sheet;
  // The run is deterministic: once to frame its path, once to draw it.
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  auto framed = RunCondition(data, def, c, seed, [&](const sim::World& w, const KobitoPoses&) {
    lo = glm::min(lo, w.kobito(0).T_table_body.p);
    hi = glm::max(hi, w.kobito(0).T_table_body.p);
  });
  if (!framed) return std::unexpected(framed.error());
  const SheetCamera cam = MakeSheetCamera(s, lo, hi);
  tr::GrayImage background{s.thumb_px.x, s.thumb_px.y,
                           std::vector<std::uint8_t>(size_t(s.thumb_px.x * s.thumb_px.y), 176)};
  std::vector<cv::Mat> frames;
  window::ColorImage image;
  const double hz = data.world.tick_hz;
  const int every = std::max(1, int(std::lround(s.frame_every_s * hz)));
  int tick = 0;
  const int first_tick = int(std::lround(def.settle_s * hz));
  auto drawn = RunCondition(data, def, c, seed, [&](const sim::World& w, const KobitoPoses& p) {
    const int t = tick++;
    if (t + 1 < first_tick || (t + 1 - first_tick) % every != 0 ||
        int(frames.size()) >= s.max_frames)
      return;
    const window::KobitoDraw kobito{.T_table_body = w.kobito(0).T_table_body, .pose = &p.pose(0)};
    window.Draw({.frame = window::View(background),
                 .T_camera_table = cam.T_camera_table,
                 .T_table_can = {},
                 .can_present = false,
                 .kobitos = std::span(&kobito, 1)});
    window.ReadBack(image);
    cv::Mat m(image.height_px, image.width_px, CV_8UC3, image.bgr.data());
    frames.push_back(m.clone());
    cv::putText(frames.back(), fmt::format("{:.1f} s", (t + 1 - first_tick) / hz), {4, 14},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {40, 40, 40}, 1, cv::LINE_AA);
  });
  if (!drawn) return std::unexpected(drawn.error());
  if (frames.empty()) return Fail(png.string(), "the run left no frames to draw");
  // The first force: an arrow into its point, 3 cm long, on the first frame.
  const sim::KobitoPush push = PushOf(def, data.character, c.first);
  const glm::dvec3 at = push.at_body_m, dir = glm::normalize(push.impulse_n_s);
  const double length_m = c.first.strong ? 0.05 : 0.03;
  auto px = [&](const glm::dvec3& p_table) {
    const glm::dvec2 q = tr::Project(cam.model, cam.T_camera_table * p_table);
    return cv::Point(int(std::lround(q.x)), int(std::lround(q.y)));
  };
  cv::arrowedLine(frames.front(), px(at - dir * length_m), px(at), {0, 0, 220}, 2, cv::LINE_AA, 0,
                  0.3);
  const int cols = std::min(s.columns, int(frames.size()));
  const int rows = (int(frames.size()) + cols - 1) / cols;
  const int header = 22;
  cv::Mat sheet(header + rows * s.thumb_px.y, cols * s.thumb_px.x, CV_8UC3,
                cv::Scalar(255, 255, 255));
  cv::putText(sheet, title, {4, 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  for (size_t i = 0; i < frames.size(); ++i)
    frames[i].copyTo(
        sheet(cv::Rect(int(i % size_t(cols)) * s.thumb_px.x,
                       header + int(i / size_t(cols)) * s.thumb_px.y, s.thumb_px.x, s.thumb_px.y)));
  return tr::SavePng(png, sheet.cols, sheet.rows, 3,
                     std::span(sheet.data, size_t(sheet.total() * sheet.elemSize())));
}

std::string ForceText(const ExperimentDef& def, const Force& f) {
  return fmt::format("height {:.2f}, lateral {:+.1f}, direction {:.0f} deg, {}",
                     def.heights[size_t(f.height)], def.lateral[size_t(f.lateral)], f.direction_deg,
                     f.strong ? "strong" : "weak");
}

int RunForces(const ExperimentArgs& args) {
  const StopSignals stop;
  auto fail = [](int code, const std::string& m) {
    fmt::print(stderr, "kobito experiment forces: {}\n", m);
    return code;
  };
  const std::filesystem::path data_dir = DataDir(args.data_dir);
  auto data = LoadSimData(data_dir);
  if (!data) return fail(kExitBadInput, data.error().message());
  auto def = LoadExperimentDef(data_dir / "experiment.toml");
  if (!def) return fail(kExitBadInput, def.error().message());
  auto settings = window::LoadWindowSettings(data_dir / "window.toml");
  if (!settings) return fail(kExitBadInput, settings.error().message());
  const std::filesystem::path dir = args.out_dir, logs = dir / "runs";
  const std::vector<Condition> grid = ExperimentGrid(*def, args.doubles);
  // An earlier experiment's files (its contact sheets are named after its own patterns).
  std::vector<std::string> outputs = {"runs.csv", "patterns.md", "summary.json"};
  for (const Condition& c : grid) outputs.push_back("runs/" + c.id + ".jsonl");
  if (auto ok = CheckOutputFolder("--out", dir, outputs, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  std::error_code ec;
  std::filesystem::create_directories(logs, ec);
  if (ec)
    return fail(kExitBadInput,
                fmt::format("{}: cannot create the folder: {}", logs.string(), ec.message()));

  // Ctrl-C or SIGTERM: after the run or contact sheet being made, whose files are whole; what
  // is not written yet is not written.
  auto stopped = [](const std::string& written) {
    return ReportStopped("kobito experiment forces",
                         written + "; the experiment's other outputs not written");
  };
  std::map<std::string, std::string> single_pattern;  // first force's id -> its pattern
  struct PatternInfo {
    int count = 0;
    size_t representative = 0;
    bool single = false;
  };
  std::map<std::string, PatternInfo> patterns;
  std::vector<std::string> pattern_order;
  std::string csv =
      "id,kind,height,lateral,direction_deg,strength,interval_s,height2,lateral2,direction2_deg,"
      "strength2,outcome,stumbled,direction,travel,travel_m,turn,turn_deg,max_pitch_deg,max_roll_"
      "deg,"
      "postures,rest_s,rested,pattern,changed_by_second\n";
  int doubles_changed = 0, timeouts = 0;
  for (size_t i = 0; i < grid.size(); ++i) {
    if (StopRequested())
      return stopped(
          fmt::format("the state logs of {} of {} runs are in {}", i, grid.size(), logs.string()));
    const Condition& c = grid[i];
    auto run = RunCondition(*data, *def, c, args.seed);
    if (!run) return fail(kExitFailure, run.error().message());  // e.g. a NaN in a state log
    const std::filesystem::path log_file = logs / (c.id + ".jsonl");
    std::string text;
    for (const std::string& line : run->lines) text += line + '\n';
    if (auto w = WriteFileAtomically(log_file, text, "the run's state log"); !w)
      return fail(kExitFailure, w.error().message());
    // The pattern is read off the written state log, as the observer reads it.
    auto traj = ReadTrajectory(log_file, run->first_force_s);
    if (!traj) return fail(kExitFailure, traj.error().message());
    const MotionFeatures f = Classify(*def, *traj);
    const std::string pattern = PatternOf(f);
    timeouts += run->rested ? 0 : 1;
    std::string changed;
    const std::string first_id = ForceId(c.first);
    if (!c.second) {
      single_pattern[first_id] = pattern;
    } else {
      const bool differs = single_pattern.at(first_id) != pattern;
      changed = differs ? "yes" : "no";
      doubles_changed += differs;
    }
    auto [it, fresh] = patterns.try_emplace(pattern, PatternInfo{0, i, !c.second});
    if (fresh) pattern_order.push_back(pattern);
    ++it->second.count;
    const Force& b = c.second ? *c.second : Force{};
    const bool d = c.second.has_value();
    csv += fmt::format(
        "{},{},{},{},{:.0f},{},{},{},{},{},{},{},{},{},{},{:.4f},{},{:.1f},{:.1f},{:.1f},{},{:.3f},"
        "{},"
        "\"{}\",{}\n",
        c.id, d ? "double" : "single", def->heights[size_t(c.first.height)],
        def->lateral[size_t(c.first.lateral)], c.first.direction_deg,
        c.first.strong ? "strong" : "weak", d ? fmt::format("{}", c.interval_s) : "",
        d ? fmt::format("{}", def->heights[size_t(b.height)]) : "",
        d ? fmt::format("{}", def->lateral[size_t(b.lateral)]) : "",
        d ? fmt::format("{:.0f}", b.direction_deg) : "", d ? (b.strong ? "strong" : "weak") : "",
        f.outcome, f.stumbled ? "yes" : "no", f.direction, f.travel, f.travel_m, f.turn, f.turn_deg,
        f.max_pitch_deg, f.max_roll_deg, f.postures, f.rest_s, run->rested ? "yes" : "no", pattern,
        changed);
  }
  if (auto w = WriteFileAtomically(dir / "runs.csv", csv, "runs.csv"); !w)
    return fail(kExitFailure, w.error().message());

  int single_count = 0;
  for (const auto& [name, info] : patterns) single_count += info.single;
  const int total = int(patterns.size());

  // Contact sheets, one per pattern, then patterns.md pointing at them.
  std::optional<window::KobitoWindow> window;
  if (!args.no_sheets) {
    const SheetCamera cam = MakeSheetCamera(def->sheet, glm::dvec3(0.0), glm::dvec3(0.0));
    auto created = window::KobitoWindow::Create(
        *settings, cam.model, data->animation.model,
        {data->world.table_size_m.x, data->world.table_size_m.z}, window::Presentation::kHidden);
    if (!created)
      return fail(kExitFailure,
                  "contact sheets need a display (or --no-sheets): " + created.error().message());
    window = std::move(*created);
  }
  std::string md = fmt::format(
      "# Motion patterns of the force experiment\n\n"
      "{} runs ({} single-force, {} double-force), seed {}. {} distinct single-force patterns "
      "(the paper: 17), {} new with double forces (the paper: 13), {} in all. "
      "The rules are in docs/character-ai.md (\"Motion patterns\").\n\n",
      grid.size(), std::count_if(grid.begin(), grid.end(), [](auto& c) { return !c.second; }),
      std::count_if(grid.begin(), grid.end(), [](auto& c) { return bool(c.second); }), args.seed,
      single_count, total - single_count, total);
  int n = 0;
  for (const std::string& name : pattern_order) {
    const PatternInfo& info = patterns.at(name);
    const Condition& c = grid[info.representative];
    const std::string sheet = fmt::format("pattern_{:02}.png", ++n);
    std::string cond = ForceText(*def, c.first);
    if (c.second)
      cond += fmt::format("; then after {} s: {}", c.interval_s, ForceText(*def, *c.second));
    md += fmt::format("## {}. {}{}\n\n{} run{}. Representative: `{}` ({}).\n\n![{}]({})\n\n", n,
                      name, info.single ? "" : " (new with a second force)", info.count,
                      info.count == 1 ? "" : "s", c.id, cond, name, sheet);
    if (StopRequested())
      return stopped(fmt::format("runs.csv and {} contact sheets written", window ? n - 1 : 0));
    if (window) {
      auto drawn = DrawSheet(*data, *def, c, args.seed, *window,
                             fmt::format("{}. {}  [{}]", n, name, c.id), dir / sheet);
      if (!drawn) return fail(kExitFailure, drawn.error().message());
    }
  }
  if (auto w = WriteFileAtomically(dir / "patterns.md", md, "patterns.md"); !w)
    return fail(kExitFailure, w.error().message());
  json::Json summary = {{"runs", grid.size()},
                        {"single_patterns", single_count},
                        {"double_new_patterns", total - single_count},
                        {"patterns", total},
                        {"doubles_changed_by_second", doubles_changed},
                        {"timeouts", timeouts},
                        {"seed", args.seed},
                        {"paper", {{"single_patterns", 17}, {"double_new_patterns", 13}}}};
  json::Json counts = json::Json::object();
  for (const std::string& name : pattern_order) counts[name] = patterns.at(name).count;
  summary["pattern_counts"] = counts;
  if (auto w = WriteJson(dir / "summary.json", summary); !w)
    return fail(kExitFailure, w.error().message());
  fmt::print(
      "{} runs: {} single-force patterns (paper 17), {} new with double forces (paper 13), {} in "
      "all; {} timed out\n",
      grid.size(), single_count, total - single_count, total, timeouts);
  fmt::print("outputs: {}/runs.csv, patterns.md, summary.json, {} contact sheets\n", dir.string(),
             window ? total : 0);
  return kExitOk;
}

// Leave-one-out nearest neighbour over the paper's 5.2 subset: each run's force guessed as the
// force of the run whose motion (ObserverFeatures, each feature scaled by its spread) is nearest.
int RunObserve(const ExperimentArgs& args) {
  auto fail = [](int code, const std::string& m) {
    fmt::print(stderr, "kobito experiment observe: {}\n", m);
    return code;
  };
  const std::filesystem::path data_dir = DataDir(args.data_dir);
  auto def = LoadExperimentDef(data_dir / "experiment.toml");
  if (!def) return fail(kExitBadInput, def.error().message());
  const std::filesystem::path dir = args.out_dir;
  const std::string report_name[] = {"observe.json"};
  if (auto ok = CheckOutputFolder("--runs", dir, report_name, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  struct Trial {
    Force force;
    std::vector<double> x;
  };
  std::vector<Trial> trials;
  for (const Condition& c : ExperimentGrid(*def, false)) {
    const auto& o = *def;
    auto in = [](const std::vector<int>& v, int i) { return std::ranges::find(v, i) != v.end(); };
    const int dir_index =
        int(std::ranges::find(o.directions_deg, c.first.direction_deg) - o.directions_deg.begin());
    if (!in(o.observed_heights, c.first.height) || !in(o.observed_lateral, c.first.lateral) ||
        !in(o.observed_directions, dir_index))
      continue;
    auto traj = ReadTrajectory(dir / "runs" / (c.id + ".jsonl"), def->settle_s);
    if (!traj)
      return fail(kExitBadInput, traj.error().message() + " (run `kobito experiment forces --out " +
                                     dir.string() + "` first)");
    trials.push_back({c.first, ObserverFeatures(*traj)});
  }
  if (trials.size() < 2) return fail(kExitBadInput, "fewer than two observed runs");
  const size_t dims = trials.front().x.size();
  std::vector<double> scale(dims, 0.0);
  for (size_t k = 0; k < dims; ++k) {
    double mean = 0.0, var = 0.0;
    for (const Trial& t : trials) mean += t.x[k];
    mean /= double(trials.size());
    for (const Trial& t : trials) var += (t.x[k] - mean) * (t.x[k] - mean);
    scale[k] = std::sqrt(var / double(trials.size()));
    if (scale[k] < 1e-9) scale[k] = 1.0;
  }
  int strength = 0, lateral = 0, height = 0, direction = 0, point_within_one = 0;
  for (size_t i = 0; i < trials.size(); ++i) {
    size_t best = i;
    double best_d = INFINITY;
    for (size_t j = 0; j < trials.size(); ++j) {
      if (j == i) continue;
      double d = 0.0;
      for (size_t k = 0; k < dims; ++k) {
        const double e = (trials[i].x[k] - trials[j].x[k]) / scale[k];
        d += e * e;
      }
      if (d < best_d) best_d = d, best = j;
    }
    const Force& truth = trials[i].force;
    const Force& guess = trials[best].force;
    strength += guess.strong == truth.strong;
    lateral += guess.lateral == truth.lateral;
    height += guess.height == truth.height;
    direction += guess.direction_deg == truth.direction_deg;
    // "Within one option" among the observed points (3 x 3): adjacent in the subset's order.
    auto rank = [](const std::vector<int>& v, int index) {
      return int(std::ranges::find(v, index) - v.begin());
    };
    point_within_one += std::abs(rank(def->observed_lateral, guess.lateral) -
                                 rank(def->observed_lateral, truth.lateral)) <= 1 &&
                        std::abs(rank(def->observed_heights, guess.height) -
                                 rank(def->observed_heights, truth.height)) <= 1;
  }
  const double n = double(trials.size());
  json::Json report = {
      {"trials", trials.size()},
      {"method", "leave-one-out nearest neighbour over the state-log features"},
      {"accuracy",
       {{"strength", strength / n},
        {"lateral_point", lateral / n},
        {"height", height / n},
        {"direction", direction / n},
        {"point_within_one_option", point_within_one / n}}},
      {"paper_subjects",
       "about half or more right for strength, lateral point and direction; both point "
       "coordinates within one option in over 90 %"}};
  if (auto w = WriteJson(dir / "observe.json", report); !w)
    return fail(kExitFailure, w.error().message());
  fmt::print(
      "observer over {} runs (3x3 points x 3 directions x 2 strengths), leave-one-out nearest "
      "neighbour:\n",
      trials.size());
  fmt::print("  strength        {:5.1f} %   (paper's subjects: about half or more)\n",
             100 * strength / n);
  fmt::print("  lateral point   {:5.1f} %   (about half or more)\n", 100 * lateral / n);
  fmt::print("  height          {:5.1f} %\n", 100 * height / n);
  fmt::print("  direction       {:5.1f} %   (about half or more)\n", 100 * direction / n);
  fmt::print("  point within one option {:5.1f} %   (over 90 %)\n", 100 * point_within_one / n);
  fmt::print("report: {}\n", (dir / "observe.json").string());
  return kExitOk;
}

}  // namespace

void AddExperimentCommand(CLI::App& app, int& exit_code) {
  CLI::App* group = app.add_subcommand(
      "experiment",
      "The paper's force experiment: push a Kobito, classify its motion, guess the force");
  group->require_subcommand(1);
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* forces = group->add_subcommand(
      "forces",
      "Push an upright Kobito over the experiment's grid; write runs.csv, patterns.md, "
      "summary.json and a contact sheet per pattern");
  forces->add_option("--out", args->out_dir, "Output folder")->required();
  forces->add_flag("--double", args->doubles,
                   "Also the double forces (a second force into the response)");
  forces
      ->add_option("--seed", args->seed,
                   "Jitter the Kobito's start with this seed (0: exactly as written)")
      ->check(SeedRange());
  forces->add_option("--data", args->data_dir, "Data folder (default: config/default)");
  forces->add_flag("--no-sheets", args->no_sheets, "Skip the contact sheets (no display needed)");
  AddForceOption(*forces, args->force);
  forces->callback([args, &exit_code] { exit_code = RunForces(*args); });
  CLI::App* observe = group->add_subcommand(
      "observe", "Guess each force of the paper's 5.2 subset back from its run's state log");
  observe->add_option("--runs", args->out_dir, "The folder `experiment forces` wrote")->required();
  observe->add_option("--data", args->data_dir, "Data folder (default: config/default)");
  AddForceOption(*observe, args->force);
  observe->callback([args, &exit_code] { exit_code = RunObserve(*args); });
}

}  // namespace kobito::runtime
