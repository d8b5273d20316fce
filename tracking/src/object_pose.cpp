#include "kobito/tracking/object_pose.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtx/quaternion.hpp>
#include <numbers>
#include <opencv2/calib3d.hpp>

#include "kobito/tracking/cv_util.hpp"
#include "kobito/tracking/projection.hpp"

namespace kobito::tracking {
namespace {

struct Correspondences {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
};

struct Candidate {
  Pose T_camera_object;
  double err_px = 0;
};

double RmsError(const Correspondences& c, const cv::Matx33d& K, const cv::Mat& dist,
                const Pose& T) {
  cv::Vec3d rvec, tvec;
  ToRvecTvec(T, rvec, tvec);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(c.object, rvec, tvec, K, dist, projected);
  double sum = 0;
  for (size_t i = 0; i < projected.size(); ++i) {
    const cv::Point2d d = projected[i] - c.image[i];
    sum += d.dot(d);
  }
  return std::sqrt(sum / double(projected.size()));
}

// The smallest angle between any of the object's axes (either sign) and the table's up axis.
double TiltFromResting(const Pose& T_table_object) {
  double best = std::numbers::pi;
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 a(0);
    a[axis] = 1;
    const double c = std::abs(glm::dot(T_table_object.q * a, glm::dvec3(0, 1, 0)));
    best = std::min(best, std::acos(std::min(1.0, c)));
  }
  return best;
}

// The object resting on one of its faces: centre at resting height, that face's axis exactly up;
// only x, z and the yaw about the table's up axis are free. Gauss-Newton on the reprojection
// error, from `start` (which must be nearly resting). Returns T_camera_object and its RMS error.
Candidate RefineResting(const Correspondences& c, const CameraModel& camera,
                        const Pose& T_camera_table, double resting_height_m,
                        const Pose& start_T_camera_object) {
  const Pose T_table_camera = Inverse(T_camera_table);
  const Pose start = T_table_camera * start_T_camera_object;
  // Level the start: turn the object axis nearest to up onto up.
  const glm::dvec3 up(0, 1, 0);
  glm::dvec3 best_axis = up;
  double best_dot = -2;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      glm::dvec3 a(0);
      a[axis] = sign;
      const glm::dvec3 world = start.q * a;
      if (glm::dot(world, up) > best_dot) best_dot = glm::dot(world, up), best_axis = world;
    }
  }
  const glm::dquat level = glm::normalize(glm::rotation(glm::normalize(best_axis), up) * start.q);
  double params[3] = {start.p.x, start.p.z, 0.0};  // x, z, yaw (rad)
  auto pose_of = [&](const double* x) {
    Pose T_table_object{{x[0], resting_height_m, x[1]}, glm::angleAxis(x[2], up) * level};
    return T_camera_table * T_table_object;
  };
  const size_t n = c.object.size();
  std::vector<double> r(2 * n), r2(2 * n);
  auto residuals = [&](const double* x, std::vector<double>& out) {
    const Pose T = pose_of(x);
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec2 px =
          Project(camera, T * glm::dvec3(c.object[i].x, c.object[i].y, c.object[i].z));
      out[2 * i] = px.x - c.image[i].x;
      out[2 * i + 1] = px.y - c.image[i].y;
    }
  };
  for (int iter = 0; iter < 10; ++iter) {
    residuals(params, r);
    cv::Matx33d JtJ = cv::Matx33d::zeros();
    cv::Vec3d Jtr(0, 0, 0);
    std::vector<double> J[3];
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;  // metres or radians
      double xp[3] = {params[0], params[1], params[2]};
      xp[k] += h;
      residuals(xp, r2);
      J[k].resize(2 * n);
      for (size_t i = 0; i < 2 * n; ++i) J[k][i] = (r2[i] - r[i]) / h;
    }
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b)
        for (size_t i = 0; i < 2 * n; ++i) JtJ(a, b) += J[a][i] * J[b][i];
      for (size_t i = 0; i < 2 * n; ++i) Jtr[a] += J[a][i] * r[i];
    }
    cv::Vec3d step;
    if (!cv::solve(JtJ, -Jtr, step, cv::DECOMP_CHOLESKY)) break;
    for (int k = 0; k < 3; ++k) params[k] += step[k];
    if (cv::norm(step) < 1e-10) break;
  }
  residuals(params, r);
  double sum = 0;
  for (double v : r) sum += v * v;
  return {pose_of(params), std::sqrt(sum / double(n))};
}

}  // namespace

std::optional<ObjectPose> SolveObjectPose(const CameraModel& camera, const TagLayout& layout,
                                          std::span<const TagDetection> detections,
                                          const PoseSettings& settings, const PosePriors& priors) {
  const cv::Matx33d K = CameraMatrix(camera);
  const cv::Mat dist = DistortionVector(camera);
  Correspondences all;
  std::vector<Candidate> candidates;
  if (priors.previous) candidates.push_back({*priors.previous});
  // One detection per tag of the layout, the most reliable (a duplicated tag, or a track with the
  // same detection thousands of times, costs no more than the tag once); kept in detection order.
  std::vector<const TagDetection*> best(layout.tags.size(), nullptr);
  for (const TagDetection& det : detections)
    if (const TagPlacement* tag = layout.Find(det.id)) {
      const TagDetection*& kept = best[size_t(tag - layout.tags.data())];
      if (!kept || det.margin > kept->margin) kept = &det;
    }
  int tags = 0;
  for (const TagDetection& det : detections) {
    const TagPlacement* tag = layout.Find(det.id);
    if (!tag || best[size_t(tag - layout.tags.data())] != &det) continue;
    ++tags;
    const auto corners = TagCornersInTag(tag->size_m);
    std::vector<cv::Point3d> tag_pts;
    std::vector<cv::Point2d> img_pts;
    for (int k = 0; k < 4; ++k) {
      const glm::dvec3 p = tag->T_object_tag * corners[k];
      all.object.emplace_back(p.x, p.y, p.z);
      all.image.emplace_back(det.corners_px[k].x, det.corners_px[k].y);
      tag_pts.emplace_back(corners[k].x, corners[k].y, corners[k].z);
      img_pts.push_back(all.image.back());
    }
    // IPPE_SQUARE wants the corners in its own order: (-h, h), (h, h), (h, -h), (-h, -h).
    std::vector<cv::Mat> rvecs, tvecs;
    try {
      cv::solvePnPGeneric(tag_pts, img_pts, K, dist, rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
    } catch (const cv::Exception&) {
      continue;  // a degenerate quad gives no candidate; the other tags may
    }
    const Pose T_tag_object = Inverse(tag->T_object_tag);
    for (size_t i = 0; i < rvecs.size(); ++i)
      candidates.push_back({FromRvecTvec(rvecs[i], tvecs[i]) * T_tag_object});
  }
  if (tags == 0 || candidates.empty()) return std::nullopt;

  // Score every candidate on all corners, refine the distinct good ones jointly.
  for (Candidate& c : candidates) c.err_px = RmsError(all, K, dist, c.T_camera_object);
  std::ranges::stable_sort(candidates, {}, &Candidate::err_px);
  std::vector<Candidate> refined;
  for (const Candidate& c : candidates) {
    if (!std::isfinite(c.err_px) || c.T_camera_object.p.z <= 0) continue;
    bool duplicate = false;
    for (const Candidate& r : refined)
      duplicate |=
          AngleBetween(r.T_camera_object.q, c.T_camera_object.q) < settings.same_rotation_rad;
    if (duplicate) continue;
    cv::Vec3d rvec, tvec;
    ToRvecTvec(c.T_camera_object, rvec, tvec);
    try {
      cv::solvePnPRefineLM(
          all.object, all.image, K, dist, rvec, tvec,
          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-12));
    } catch (const cv::Exception&) {
      continue;
    }
    Candidate r{FromRvecTvec(rvec, tvec)};
    r.err_px = RmsError(all, K, dist, r.T_camera_object);
    if (std::isfinite(r.err_px) && r.T_camera_object.p.z > 0) refined.push_back(r);
    if (refined.size() == 3) break;
  }
  if (refined.empty()) return std::nullopt;
  std::ranges::stable_sort(refined, {}, &Candidate::err_px);

  // Ambiguity: the runner-up (a different rotation) nearly as good as the best.
  const Candidate* chosen = &refined[0];
  bool ambiguous = false;
  if (refined.size() > 1) {
    const Candidate& second = refined[1];
    const bool close =
        second.err_px <= settings.ambiguity_ratio * std::max(refined[0].err_px, 0.05) &&
        AngleBetween(second.T_camera_object.q, refined[0].T_camera_object.q) >
            settings.same_rotation_rad;
    if (close) {
      ambiguous = true;
      const Candidate* pair[2] = {&refined[0], &second};
      bool decided = false;
      // A low object rests on one of its faces.
      if (priors.T_camera_table) {
        const Pose T_table_camera = Inverse(*priors.T_camera_table);
        double tilt[2];
        bool low[2];
        for (int i = 0; i < 2; ++i) {
          const Pose T_table_object = T_table_camera * pair[i]->T_camera_object;
          tilt[i] = TiltFromResting(T_table_object);
          low[i] = T_table_object.p.y < priors.resting_height_m + settings.resting_slack_m;
        }
        for (int i = 0; i < 2 && !decided; ++i) {
          if (low[i] && tilt[i] < settings.resting_tilt_rad &&
              tilt[1 - i] >= settings.resting_tilt_rad) {
            chosen = pair[i];
            decided = true;
          }
        }
      }
      // Otherwise the one nearer last frame's rotation.
      if (!decided && priors.previous) {
        const double a0 = AngleBetween(pair[0]->T_camera_object.q, priors.previous->q);
        const double a1 = AngleBetween(pair[1]->T_camera_object.q, priors.previous->q);
        chosen = a1 < a0 ? pair[1] : pair[0];
      }
    }
  }
  // A clear winner that would turn the object further than it can in a frame, while the
  // runner-up continues the previous pose and fits too: a flip on noise, keep the continuation.
  if (!ambiguous && priors.previous && refined.size() > 1 &&
      refined[1].err_px <= settings.max_err_px &&
      AngleBetween(refined[0].T_camera_object.q, priors.previous->q) > settings.max_turn_rad &&
      AngleBetween(refined[1].T_camera_object.q, priors.previous->q) <= settings.max_turn_rad) {
    chosen = &refined[1];
    ambiguous = true;
  }
  if (chosen->err_px > settings.max_err_px) return std::nullopt;
  ObjectPose result{chosen->T_camera_object, tags, chosen->err_px, ambiguous, false};
  // A low, nearly level object is taken to rest on the table when that explains the corners
  // about as well: fewer free parameters, so a single face's tilt and depth noise vanish.
  if (priors.T_camera_table) {
    const Pose T_table_object = Inverse(*priors.T_camera_table) * chosen->T_camera_object;
    if (T_table_object.p.y < priors.resting_height_m + settings.resting_slack_m &&
        TiltFromResting(T_table_object) < settings.try_resting_tilt_rad) {
      const Candidate resting = RefineResting(all, camera, *priors.T_camera_table,
                                              priors.resting_height_m, chosen->T_camera_object);
      if (std::isfinite(resting.err_px) &&
          resting.err_px <= std::max(settings.resting_err_ratio * chosen->err_px,
                                     chosen->err_px + settings.resting_err_slack_px)) {
        result.T_camera_object = resting.T_camera_object;
        result.err_px = resting.err_px;
        result.resting = true;
      }
    }
  }
  return result;
}

}  // namespace kobito::tracking
