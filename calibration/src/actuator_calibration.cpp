#include "kobito/calibration/actuator_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <sstream>

#include "kobito/calibration/site_calibration.hpp"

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

Result<void> SaveActuatorSection(const std::filesystem::path& file, const Pose& T,
                                 std::string_view comment) {
  return SaveSiteSection(
      file, "actuator",
      fmt::format(
          "[actuator]\n# {}\np = [{:.6f}, {:.6f}, {:.6f}]\nq = [{:.9f}, {:.9f}, {:.9f}, {:.9f}]\n",
          comment, T.p.x, T.p.y, T.p.z, T.q.w, T.q.x, T.q.y, T.q.z));
}

}  // namespace kobito::calibration
