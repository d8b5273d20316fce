#include "layout_bundle.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <fmt/format.h>

#include <cmath>

#include "kobito/tracking/projection.hpp"

namespace kobito::calibration {

using tracking::TagDetection;

PoseParams ToParams(const Pose& T) {
  const glm::dquat q = T.q.w < 0 ? -T.q : T.q;
  const double quat[4] = {q.w, q.x, q.y, q.z};
  PoseParams x;
  ceres::QuaternionToAngleAxis(quat, x.data());
  x[3] = T.p.x, x[4] = T.p.y, x[5] = T.p.z;
  return x;
}

Pose FromParams(const PoseParams& x) {
  double quat[4];
  ceres::AngleAxisToQuaternion(x.data(), quat);
  return {{x[3], x[4], x[5]}, glm::normalize(glm::dquat(quat[0], quat[1], quat[2], quat[3]))};
}

namespace {

// tracking::Project for automatic differentiation. The residuals reported are tracking::Project's,
// so a noise-free capture solving to zero residual (a test) shows the two agree.
template <class T>
void ProjectT(const CameraModel& c, const T* p, T* px) {
  const T x = p[0] / p[2], y = p[1] / p[2];
  const auto& [k1, k2, p1, p2, k3] = c.distortion;
  const T r2 = x * x + y * y;
  const T radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const T xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const T yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  px[0] = c.fx_px * xd + c.cx_px;
  px[1] = c.fy_px * yd + c.cy_px;
}

// One corner: its pixel from T_camera_object (frame) and T_object_tag (tag) minus the detected one.
struct CornerError {
  CameraModel camera;
  glm::dvec3 corner_tag;
  glm::dvec2 detected_px;

  template <class T>
  bool operator()(const T* frame, const T* tag, T* residual) const {
    const T c[3] = {T(corner_tag.x), T(corner_tag.y), T(corner_tag.z)};
    T p_object[3], p_camera[3], px[2];
    ceres::AngleAxisRotatePoint(tag, c, p_object);
    for (int i = 0; i < 3; ++i) p_object[i] += tag[3 + i];
    ceres::AngleAxisRotatePoint(frame, p_object, p_camera);
    for (int i = 0; i < 3; ++i) p_camera[i] += frame[3 + i];
    if (p_camera[2] < 1e-6) return false;
    ProjectT(camera, p_camera, px);
    residual[0] = px[0] - detected_px.x;
    residual[1] = px[1] - detected_px.y;
    return true;
  }
};

}  // namespace

std::array<double, 4> CornerResiduals(const CameraModel& camera, const Pose& T_camera_object,
                                      const TagPlacement& tag, const Pose& T_object_tag,
                                      const TagDetection& det) {
  const auto corners = tracking::TagCornersInTag(tag.size_m);
  std::array<double, 4> r;
  for (int k = 0; k < 4; ++k)
    r[k] = glm::length(tracking::Project(camera, T_camera_object * (T_object_tag * corners[k])) -
                       det.corners_px[k]);
  return r;
}

double Rms(const std::array<double, 4>& r) {
  double s = 0;
  for (double v : r) s += v * v;
  return std::sqrt(s / 4);
}

Result<void> Solve(const LayoutProblem& problem, const std::vector<Observation>& obs,
                   const LayoutSolverSettings& settings, int reference, Solved& x) {
  ceres::Problem::Options options;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem solver(options);
  ceres::HuberLoss huber(settings.huber_px);
  for (const Observation& o : obs) {
    const auto corners = tracking::TagCornersInTag(problem.nominal.tags[o.tag].size_m);
    for (int k = 0; k < 4; ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<CornerError, 2, 6, 6>(
          new CornerError{problem.camera, corners[k], o.detection->corners_px[k]});
      solver.AddResidualBlock(cost, &huber, x.frames[o.frame].data(), x.tags[o.tag].data());
    }
  }
  solver.SetParameterBlockConstant(x.tags[reference].data());
  ceres::Solver::Options solve;
  solve.linear_solver_type = ceres::DENSE_SCHUR;
  solve.max_num_iterations = 200;
  solve.function_tolerance = 1e-12;
  solve.gradient_tolerance = 1e-12;
  solve.parameter_tolerance = 1e-12;
  solve.num_threads = 1;
  solve.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solve, &solver, &summary);
  if (!summary.IsSolutionUsable())
    return Fail(fmt::format("{} layout", problem.nominal.name),
                fmt::format("the bundle adjustment failed: {}", summary.message));
  return {};
}

}  // namespace kobito::calibration
