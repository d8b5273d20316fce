#include "kobito/calibration/actuator_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <sstream>

#include "kobito/calibration/site_calibration.hpp"
#include "kobito/config/reader.hpp"

namespace kobito::calibration {
namespace {

struct Solved {
  double angle_rad = 0, scale = 1;
  StageTransform T;
};

// Umeyama's closed form in 2D over the points `use` selects, stage y flipped first if mirrored.
Solved Solve(std::span<const StagePoint> points, const std::vector<bool>& use, bool mirrored,
             bool fit_scale) {
  const glm::dvec2 flip(1.0, mirrored ? -1.0 : 1.0);
  glm::dvec2 mean_a(0.0), mean_b(0.0);
  int n = 0;
  for (size_t i = 0; i < points.size(); ++i)
    if (use[i]) mean_a += points[i].stage_m * flip, mean_b += points[i].table_xz_m, ++n;
  mean_a /= double(n), mean_b /= double(n);
  double c = 0, s = 0, saa = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const glm::dvec2 a = points[i].stage_m * flip - mean_a, b = points[i].table_xz_m - mean_b;
    c += glm::dot(a, b), s += a.x * b.y - a.y * b.x, saa += glm::dot(a, a);
  }
  Solved out;
  out.angle_rad = std::atan2(s, c);
  out.scale = fit_scale ? std::hypot(c, s) / saa : 1.0;
  const StageTransform R = StageTransform::Similarity(out.angle_rad, out.scale, {0, 0});
  out.T = StageTransform::Similarity(out.angle_rad, out.scale, mean_b - R.A * mean_a, mirrored);
  return out;
}

void Score(std::span<const StagePoint> points, StageFit& fit) {
  fit.residual_m.resize(points.size());
  double sum = 0;
  fit.inliers = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    fit.residual_m[i] =
        glm::length(fit.T_table_stage.ToTable(points[i].stage_m) - points[i].table_xz_m);
    if (fit.inlier[i]) sum += fit.residual_m[i] * fit.residual_m[i], ++fit.inliers;
  }
  fit.rms_m = std::sqrt(sum / double(std::max(fit.inliers, 1)));
}

StageFit FitInliers(std::span<const StagePoint> points, const std::vector<bool>& use,
                    const StageFitOptions& options) {
  StageFit best;
  for (bool mirrored : {false, true}) {
    if (mirrored && !options.mirrored) break;
    const Solved s = Solve(points, use, mirrored, options.scale);
    StageFit fit{.T_table_stage = s.T,
                 .angle_rad = s.angle_rad,
                 .scale = s.scale,
                 .mirrored = mirrored,
                 .residual_m = {},
                 .inlier = use};
    Score(points, fit);
    if (!mirrored || fit.rms_m < best.rms_m) best = std::move(fit);
  }
  return best;
}

// Smallest eigenvalue of the stage points' covariance: how far they spread across their line.
double Spread(std::span<const StagePoint> points, const std::vector<bool>& use) {
  glm::dvec2 mean(0.0);
  int n = 0;
  for (size_t i = 0; i < points.size(); ++i)
    if (use[i]) mean += points[i].stage_m, ++n;
  mean /= double(n);
  double xx = 0, xy = 0, yy = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const glm::dvec2 d = points[i].stage_m - mean;
    xx += d.x * d.x, xy += d.x * d.y, yy += d.y * d.y;
  }
  xx /= n, xy /= n, yy /= n;
  const double tr = xx + yy, det = xx * yy - xy * xy;
  return tr / 2 - std::sqrt(std::max(0.0, tr * tr / 4 - det));
}

}  // namespace

Result<StageFit> FitStageTransform(std::span<const StagePoint> points,
                                   const StageFitOptions& options) {
  const int min_points = std::max(options.min_points, 3);
  std::vector<bool> use(points.size(), true);
  for (const StagePoint& p : points)
    if (!std::isfinite(p.stage_m.x + p.stage_m.y + p.table_xz_m.x + p.table_xz_m.y))
      return Fail("actuator fit", "a point has a NaN or infinite coordinate");
  for (;;) {
    const int n = int(std::count(use.begin(), use.end(), true));
    if (n < min_points)
      return Fail("actuator fit",
                  fmt::format("{} of {} points left after rejecting those off by more than {:.1f} "
                              "mm; at least {} are needed",
                              n, points.size(), options.outlier_m * 1e3, min_points));
    // 1 mm across their line: a grid on a line cannot tell a rotation from a mirror.
    if (Spread(points, use) < 1e-6)
      return Fail("actuator fit", "the stage points lie on a line: they must span an area");
    StageFit fit = FitInliers(points, use, options);
    size_t worst = 0;
    for (size_t i = 0; i < points.size(); ++i)
      if (use[i] && (!use[worst] || fit.residual_m[i] > fit.residual_m[worst])) worst = i;
    if (fit.residual_m[worst] <= options.outlier_m) return fit;
    use[worst] = false;
  }
}

Result<ActuatorCalibrationDef> LoadActuatorCalibrationDef(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  ActuatorCalibrationDef d;
  TableReader grid = doc->root().Table("grid");
  const std::vector<double> points = grid.NumberList("points", Between(2, 20));
  if (points.size() != 2 || points[0] != std::floor(points[0]) ||
      points[1] != std::floor(points[1]))
    grid.Error("points", "must be two whole numbers [x, y]");
  else
    d.grid_x = int(points[0]), d.grid_y = int(points[1]);
  d.grid_half_size_m = grid.Vec2("half_size_m", {.min = 0.0, .max = 10.0, .min_open = true});
  TableReader motion = doc->root().Table("motion");
  d.settle_s = motion.Number("settle_s", Between(0.0, 60.0));
  d.move_timeout_s = motion.Number("move_timeout_s", {.min = 0.0, .max = 600.0, .min_open = true});
  d.approach_m = motion.Number("approach_m", {.min = 0.0, .max = 0.1, .min_open = true});
  d.rest_m = motion.Number("rest_m", {.min = 0.0, .max = 0.01, .min_open = true});
  d.rest_m_s = motion.Number("rest_m_s", {.min = 0.0, .max = 0.1, .min_open = true});
  d.step_s = motion.Number("step_s", Between(0.0005, 0.1));
  d.connect_timeout_s = doc->root().Table("device").Number(
      "connect_timeout_s", {.min = 0.0, .max = 60.0, .min_open = true});
  TableReader observe = doc->root().Table("observe");
  d.frames = observe.Integer("frames", Between(1, 1000));
  d.max_missed_frames = observe.Integer("max_missed_frames", Between(0, 100000));
  TableReader fit = doc->root().Table("fit");
  d.fit.mirrored = fit.Bool("mirrored");
  d.fit.scale = fit.Bool("scale");
  d.fit.outlier_m = fit.Number("outlier_m", {.min = 0.0, .max = 1.0, .min_open = true});
  d.fit.min_points = fit.Integer("min_points", Between(3, 10000));
  d.max_rms_m = fit.Number("max_rms_m", {.min = 0.0, .max = 1.0, .min_open = true});
  d.stage_height_m = doc->root().Table("stage").Number("height_m", Between(-1, 1));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
}

Result<void> SaveActuatorSection(const std::filesystem::path& file, const Pose& T,
                                 std::string_view comment) {
  return SaveSiteSection(
      file, "actuator",
      fmt::format(
          "[actuator]\n# {}\np = [{:.6f}, {:.6f}, {:.6f}]\nq = [{:.9f}, {:.9f}, {:.9f}, {:.9f}]\n",
          comment, T.p.x, T.p.y, T.p.z, T.q.w, T.q.x, T.q.y, T.q.z));
}

}  // namespace kobito::calibration
