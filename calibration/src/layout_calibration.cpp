#include "kobito/calibration/layout_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <glm/gtx/quaternion.hpp>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>

#include "kobito/tracking/layout_file.hpp"
#include "kobito/tracking/object_pose.hpp"
#include "kobito/tracking/projection.hpp"
#include "layout_bundle.hpp"

namespace kobito::calibration {
namespace {

using tracking::TagDetection;

// The table's tags must span a plane: the second principal spread of their centres at least this.
constexpr double kMinPlaneSpreadM = 0.01;

std::string IdList(const TagLayout& layout, const std::vector<int>& tag_indices) {
  std::string s;
  for (size_t i = 0; i < tag_indices.size(); ++i)
    s += fmt::format("{}{}", i == 0 ? "" : ", ", layout.tags[tag_indices[i]].id);
  return s;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int i) { return parent[i] == i ? i : parent[i] = Find(parent[i]); }
  bool Join(int a, int b) {
    a = Find(a), b = Find(b);
    if (a == b) return false;
    parent[std::max(a, b)] = std::min(a, b);
    return true;
  }
};

// Frames of the observations grouped: for each frame (in capture order) its observations.
std::map<int, std::vector<const Observation*>> ByFrame(const std::vector<Observation>& obs) {
  std::map<int, std::vector<const Observation*>> frames;
  for (const Observation& o : obs) frames[o.frame].push_back(&o);
  return frames;
}

// Whether the observations can determine every tag relative to the reference: enough frames that
// show two or more tags, every tag in the reference's group of co-visible tags, enough views of
// each. The messages name the tags and say what to capture.
Result<void> CheckCoverage(const LayoutProblem& problem, const std::vector<Observation>& obs,
                           const LayoutSolverSettings& settings, int reference) {
  const TagLayout& layout = problem.nominal;
  const size_t n = layout.tags.size();
  std::vector<int> seen(n, 0), together(n, 0);
  std::vector<std::vector<bool>> pair(n, std::vector<bool>(n, false));
  UnionFind groups(n);
  int covisible_frames = 0;
  for (const auto& [frame, list] : ByFrame(obs)) {
    for (const Observation* o : list) ++seen[o->tag];
    if (list.size() < 2) continue;
    ++covisible_frames;
    for (const Observation* a : list) {
      ++together[a->tag];
      for (const Observation* b : list) {
        if (a->tag != b->tag) pair[a->tag][b->tag] = true;
        groups.Join(a->tag, b->tag);
      }
    }
  }
  const std::string where = fmt::format("{} layout", layout.name);
  if (covisible_frames < settings.min_frames)
    return Fail(where, fmt::format("only {} frames show two or more of its tags (at least {} are "
                                   "needed): capture more frames in which two or more of the "
                                   "{}'s tags are in view at once, from different angles",
                                   covisible_frames, settings.min_frames, layout.name));
  if (together[reference] == 0)
    return Fail(where, fmt::format("the reference tag {} is never seen together with another of "
                                   "its tags: capture frames that show tag {} with its "
                                   "neighbours, or choose another reference tag",
                                   layout.tags[reference].id, layout.tags[reference].id));
  std::vector<int> linked, cut_off;
  for (size_t i = 0; i < n; ++i)
    (groups.Find(int(i)) == groups.Find(reference) ? linked : cut_off).push_back(int(i));
  if (!cut_off.empty()) {
    std::string details;
    for (int t : cut_off) {
      std::vector<int> partners;
      for (size_t j = 0; j < n; ++j)
        if (pair[t][j]) partners.push_back(int(j));
      const int id = layout.tags[t].id;
      std::string what = seen[t] == 0 ? fmt::format("tag {} was never seen", id)
                         : partners.empty()
                             ? fmt::format(
                                   "tag {} was seen in {} frames but never together "
                                   "with another of the {}'s tags",
                                   id, seen[t], layout.name)
                             : fmt::format(
                                   "tag {} is never seen together with tags {} (only "
                                   "with tags {})",
                                   id, IdList(layout, linked), IdList(layout, partners));
      details += (details.empty() ? "" : "; ") + what;
    }
    return Fail(where,
                fmt::format("{}: capture frames that show {} {} together with at least one of "
                            "tags {}",
                            details, cut_off.size() == 1 ? "tag" : "each of tags",
                            IdList(layout, cut_off), IdList(layout, linked)));
  }
  for (size_t i = 0; i < n; ++i) {
    if (together[i] >= settings.min_views_per_tag) continue;
    std::vector<int> partners;
    for (size_t j = 0; j < n; ++j)
      if (pair[i][j]) partners.push_back(int(j));
    return Fail(where,
                fmt::format("tag {} is seen together with other tags of the {} in only {} "
                            "frames (at least {} are needed): capture more frames that "
                            "show tag {} with one of tags {}",
                            layout.tags[i].id, layout.name, together[i], settings.min_views_per_tag,
                            layout.tags[i].id, IdList(layout, partners)));
  }
  return {};
}

// The mean of poses whose rotations are close (sign-aligned quaternion sum).
Pose MeanPose(const std::vector<Pose>& poses) {
  glm::dvec3 p(0);
  glm::dvec4 q(0);
  for (const Pose& pose : poses) {
    p += pose.p;
    const glm::dvec4 v(pose.q.w, pose.q.x, pose.q.y, pose.q.z);
    q += glm::dot(v, q) < 0 ? -v : v;
  }
  const glm::dvec4 u = glm::normalize(q);
  return {p / double(poses.size()), glm::dquat(u.x, u.y, u.z, u.w)};
}

// T_a_b of two tags from the frames that show both: the largest group of per-frame estimates
// that agree in rotation within consensus_rad (a planar tag's pose may flip), averaged.
Pose RelativePose(const std::vector<std::pair<const Observation*, const Observation*>>& seen,
                  double consensus_rad) {
  std::vector<Pose> each;
  for (const auto& [a, b] : seen)
    each.push_back(tracking::Inverse(a->T_camera_tag) * b->T_camera_tag);
  size_t best = 0, best_count = 0;
  for (size_t i = 0; i < each.size(); ++i) {
    size_t count = 0;
    for (const Pose& other : each)
      count += tracking::AngleBetween(each[i].q, other.q) < consensus_rad;
    if (count > best_count) best = i, best_count = count;
  }
  std::vector<Pose> agreeing;
  for (const Pose& other : each)
    if (tracking::AngleBetween(each[best].q, other.q) < consensus_rad) agreeing.push_back(other);
  return MeanPose(agreeing);
}

// The starting layout: tag poses chained from the reference through a maximum spanning tree of
// the co-visibility graph (edges weighted by the frames showing both tags).
std::vector<Pose> StartLayout(const LayoutProblem& problem, const std::vector<Observation>& obs,
                              int reference, const LayoutSolverSettings& settings) {
  const size_t n = problem.nominal.tags.size();
  std::map<std::pair<int, int>, std::vector<std::pair<const Observation*, const Observation*>>>
      edges;
  for (const auto& [frame, list] : ByFrame(obs))
    for (const Observation* a : list)
      for (const Observation* b : list)
        if (a->tag < b->tag) edges[{a->tag, b->tag}].push_back({a, b});
  std::vector<std::pair<int, int>> order;
  for (const auto& [key, list] : edges) order.push_back(key);
  std::ranges::stable_sort(
      order, [&](const auto& x, const auto& y) { return edges[x].size() > edges[y].size(); });
  UnionFind tree(n);
  std::vector<std::vector<std::pair<int, Pose>>> next(n);  // tag -> (neighbour, T_tag_neighbour)
  for (const auto& [a, b] : order) {
    if (!tree.Join(a, b)) continue;
    const Pose T_a_b = RelativePose(edges[{a, b}], settings.consensus_rad);
    next[a].push_back({b, T_a_b});
    next[b].push_back({a, tracking::Inverse(T_a_b)});
  }
  std::vector<std::optional<Pose>> T_object_tag(n);
  T_object_tag[reference] = problem.nominal.tags[reference].T_object_tag;
  std::vector<int> todo{reference};
  while (!todo.empty()) {
    const int t = todo.back();
    todo.pop_back();
    for (const auto& [u, T_t_u] : next[t]) {
      if (T_object_tag[u]) continue;
      T_object_tag[u] = *T_object_tag[t] * T_t_u;
      todo.push_back(u);
    }
  }
  std::vector<Pose> out;
  for (const auto& T : T_object_tag) out.push_back(*T);  // CheckCoverage: all are linked
  return out;
}

// The table frame from the tags: their fitted plane becomes the table top (y = the nominal tags'
// mean height, normal +y); in that plane, the rigid fit of the tag centres onto the nominal
// layout's places the origin and the axes. A fit over all tags, not the reference alone: a single
// 6 cm tag's heading, carried a metre across the table, would move the far tags by millimetres.
// Returns each tag's distance from the plane, m.
Result<std::vector<double>> AlignToTable(const TagLayout& nominal,
                                         std::vector<Pose>& T_object_tag) {
  const size_t n = T_object_tag.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  glm::dvec3 outward(0);
  for (const Pose& T : T_object_tag) {
    mean += Eigen::Vector3d(T.p.x, T.p.y, T.p.z) / double(n);
    outward += T.q * glm::dvec3(0, 0, -1);  // the tag frame's z points into the surface
  }
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Pose& T : T_object_tag) {
    const Eigen::Vector3d d = Eigen::Vector3d(T.p.x, T.p.y, T.p.z) - mean;
    scatter += d * d.transpose() / double(n);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);  // ascending eigenvalues
  if (n < 3 || std::sqrt(std::max(0.0, eigen.eigenvalues()[1])) < kMinPlaneSpreadM)
    return Fail(fmt::format("{} layout", nominal.name),
                "its tags lie on a line (or there are fewer than three): they do not define the "
                "table's plane; add tags spread over the table");
  const Eigen::Vector3d e = eigen.eigenvectors().col(0);
  glm::dvec3 normal(e.x(), e.y(), e.z());
  if (glm::dot(normal, outward) < 0) normal = -normal;
  const glm::dvec3 up(0, 1, 0);
  const glm::dvec3 centre(mean.x(), mean.y(), mean.z());
  const Pose level{{0, 0, 0}, glm::rotation(glm::normalize(normal), up)};
  std::vector<glm::dvec3> levelled, nominal_centres;
  for (size_t i = 0; i < n; ++i) {
    levelled.push_back(level * T_object_tag[i].p);
    nominal_centres.push_back(nominal.tags[i].T_object_tag.p);
  }
  const Pose align = FitRigid(levelled, nominal_centres, up) * level;
  std::vector<double> off_plane(n);
  for (size_t i = 0; i < n; ++i) {
    off_plane[i] = std::abs((level * (T_object_tag[i].p - centre)).y);
    T_object_tag[i] = align * T_object_tag[i];
    T_object_tag[i].q = glm::normalize(T_object_tag[i].q);
  }
  return off_plane;
}

// Every tag's corners, T_object_tag[i] placing nominal tag i.
std::vector<glm::dvec3> Corners(const TagLayout& nominal, const std::vector<Pose>& T_object_tag) {
  std::vector<glm::dvec3> out;
  for (size_t i = 0; i < nominal.tags.size(); ++i)
    for (const glm::dvec3& c : tracking::TagCornersInTag(nominal.tags[i].size_m))
      out.push_back(T_object_tag[i] * c);
  return out;
}

// Places the tags (in the order of problem.nominal) in the object frame problem.frame defines;
// returns each tag's distance from the table's plane (kTablePlane), else zeros.
Result<std::vector<double>> PlaceInFrame(const LayoutProblem& problem, int reference,
                                         std::vector<Pose>& T_object_tag) {
  const TagLayout& nominal = problem.nominal;
  if (problem.frame == ObjectFrame::kTablePlane) return AlignToTable(nominal, T_object_tag);
  Pose T_frame;
  if (problem.frame == ObjectFrame::kReferenceTag) {
    T_frame = nominal.tags[reference].T_object_tag * tracking::Inverse(T_object_tag[reference]);
  } else {
    std::vector<Pose> nominal_poses;
    for (const TagPlacement& t : nominal.tags) nominal_poses.push_back(t.T_object_tag);
    T_frame = FitRigid(Corners(nominal, T_object_tag), Corners(nominal, nominal_poses));
  }
  for (Pose& T : T_object_tag) T = {T_frame * T.p, glm::normalize(T_frame.q * T.q)};
  return std::vector<double>(T_object_tag.size(), 0.0);
}

int IndexOf(const TagLayout& layout, int id) {
  for (size_t i = 0; i < layout.tags.size(); ++i)
    if (layout.tags[i].id == id) return int(i);
  return -1;
}

}  // namespace

Result<LayoutCalibration> CalibrateLayout(const LayoutProblem& problem,
                                          std::span<const CaptureFrame> capture,
                                          const LayoutSolverSettings& settings) {
  const TagLayout& nominal = problem.nominal;
  const std::string where = fmt::format("{} layout", nominal.name);
  const int reference = IndexOf(nominal, problem.reference_id);
  if (reference < 0)
    return Fail(where,
                fmt::format("the reference tag {} is not in the layout", problem.reference_id));

  // Every detection of the layout's tags with the pose of the tag alone; a tag found twice in one
  // frame (a misread id) is left out of that frame.
  PoseSettings single = problem.pose;
  single.max_err_px = settings.max_view_err_px;
  std::vector<Observation> obs;
  for (size_t f = 0; f < capture.size(); ++f) {
    for (const TagDetection& det : capture[f].detections) {
      const auto tag = std::ranges::find(nominal.tags, det.id, &TagPlacement::id);
      if (tag == nominal.tags.end()) continue;
      if (std::ranges::count(capture[f].detections, det.id, &TagDetection::id) > 1) continue;
      const TagLayout alone{nominal.name, nominal.family, {{tag->id, tag->size_m, Pose{}}}};
      const auto pose =
          tracking::SolveObjectPose(problem.camera, alone, std::span(&det, 1), single, {});
      if (!pose) continue;
      obs.push_back({int(f), int(tag - nominal.tags.begin()), &det, pose->T_camera_object});
    }
  }
  if (auto ok = CheckCoverage(problem, obs, settings, reference); !ok)
    return std::unexpected(ok.error());

  // Start: the chained layout, and each frame's object pose from it.
  const std::vector<Pose> start = StartLayout(problem, obs, reference, settings);
  TagLayout start_layout = nominal;
  for (size_t i = 0; i < start.size(); ++i) start_layout.tags[i].T_object_tag = start[i];
  Solved x;
  x.frames.resize(capture.size());
  for (const Pose& T : start) x.tags.push_back(ToParams(T));
  PoseSettings joint = problem.pose;
  joint.max_err_px = std::numeric_limits<double>::infinity();
  std::vector<Observation> used;
  for (const auto& [frame, list] : ByFrame(obs)) {
    if (list.size() < 2) continue;
    std::vector<TagDetection> dets;
    for (const Observation* o : list) dets.push_back(*o->detection);
    const auto pose = tracking::SolveObjectPose(problem.camera, start_layout, dets, joint, {});
    if (!pose) continue;
    x.frames[frame] = ToParams(pose->T_camera_object);
    for (const Observation* o : list) used.push_back(*o);
  }
  if (auto ok = CheckCoverage(problem, used, settings, reference); !ok)
    return std::unexpected(ok.error());

  // Solve, leave out the observations that still fit badly (a misdetected corner, a tag peeling
  // off during the capture), solve again.
  if (auto ok = Solve(problem, used, settings, reference, x); !ok)
    return std::unexpected(ok.error());
  auto residuals = [&](const Observation& o) {
    return CornerResiduals(problem.camera, FromParams(x.frames[o.frame]), nominal.tags[o.tag],
                           FromParams(x.tags[o.tag]), *o.detection);
  };
  std::vector<Observation> kept;
  for (const Observation& o : used)
    if (Rms(residuals(o)) <= settings.max_view_err_px) kept.push_back(o);
  if (kept.size() != used.size()) {
    if (auto ok = CheckCoverage(problem, kept, settings, reference); !ok)
      return std::unexpected(ok.error());
    if (auto ok = Solve(problem, kept, settings, reference, x); !ok)
      return std::unexpected(ok.error());
  }

  LayoutCalibration result;
  result.layout = nominal;
  result.frames_total = int(capture.size());
  result.frames_used = int(ByFrame(kept).size());
  std::vector<Pose> T_object_tag;
  for (const PoseParams& t : x.tags) T_object_tag.push_back(FromParams(t));
  for (size_t i = 0; i < nominal.tags.size(); ++i)
    result.tags.push_back({.id = nominal.tags[i].id});
  double sum_sq = 0;
  std::vector<double> tag_sum_sq(nominal.tags.size(), 0);
  for (const Observation& o : kept) {
    TagReport& r = result.tags[o.tag];
    ++r.views;
    for (double v : residuals(o)) {
      tag_sum_sq[o.tag] += v * v;
      sum_sq += v * v;
      r.max_px = std::max(r.max_px, v);
    }
  }
  result.rms_px = std::sqrt(sum_sq / (4.0 * double(kept.size())));
  auto off_plane = PlaceInFrame(problem, reference, T_object_tag);
  if (!off_plane) return std::unexpected(off_plane.error());
  for (size_t i = 0; i < off_plane->size(); ++i)
    result.tags[i].off_plane_mm = 1000 * (*off_plane)[i];
  for (size_t i = 0; i < nominal.tags.size(); ++i) {
    TagReport& r = result.tags[i];
    r.rms_px = std::sqrt(tag_sum_sq[i] / (4.0 * r.views));
    r.suspect = r.rms_px > settings.warn_tag_rms_px;
    const Pose& nominal_pose = nominal.tags[i].T_object_tag;
    r.moved_mm = 1000 * glm::length(T_object_tag[i].p - nominal_pose.p);
    r.turned_deg = glm::degrees(tracking::AngleBetween(T_object_tag[i].q, nominal_pose.q));
    result.layout.tags[i].T_object_tag = T_object_tag[i];
  }
  return result;
}

Pose FitRigid(std::span<const glm::dvec3> from, std::span<const glm::dvec3> to,
              std::optional<glm::dvec3> axis) {
  glm::dvec3 from_mean(0), to_mean(0);
  for (size_t i = 0; i < from.size(); ++i) {
    from_mean += from[i] / double(from.size());
    to_mean += to[i] / double(to.size());
  }
  glm::dquat R(1, 0, 0, 0);
  if (axis) {
    // R about u by angle a turns m into m_par + cos(a) m_perp + sin(a) u x m: the sum of
    // c . R m is largest at a = atan2(sum c . (u x m), sum c . m_perp).
    const glm::dvec3 u = glm::normalize(*axis);
    double cos_sum = 0, sin_sum = 0;
    for (size_t i = 0; i < from.size(); ++i) {
      const glm::dvec3 m = from[i] - from_mean, c = to[i] - to_mean;
      cos_sum += glm::dot(c, m - u * glm::dot(u, m));
      sin_sum += glm::dot(c, glm::cross(u, m));
    }
    R = glm::angleAxis(std::atan2(sin_sum, cos_sum), u);
  } else {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < from.size(); ++i) {
      const glm::dvec3 m = from[i] - from_mean, c = to[i] - to_mean;
      H += Eigen::Vector3d(m.x, m.y, m.z) * Eigen::Vector3d(c.x, c.y, c.z).transpose();
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
    const Eigen::Quaterniond q(svd.matrixV() * D * svd.matrixU().transpose());
    R = glm::normalize(glm::dquat(q.w(), q.x(), q.y(), q.z()));
  }
  return {to_mean - R * from_mean, R};
}

Result<TagLayout> InObjectFrame(const LayoutProblem& problem, const TagLayout& layout) {
  TagLayout out = problem.nominal;
  std::vector<Pose> T_object_tag;
  for (const TagPlacement& t : problem.nominal.tags) {
    const TagPlacement* u = layout.Find(t.id);
    if (!u) return Fail(layout.name + " layout", fmt::format("tag {} is missing", t.id));
    T_object_tag.push_back(u->T_object_tag);
  }
  const int reference = IndexOf(problem.nominal, problem.reference_id);
  if (reference < 0)
    return Fail(problem.nominal.name + " layout",
                fmt::format("the reference tag {} is not in the layout", problem.reference_id));
  if (auto placed = PlaceInFrame(problem, reference, T_object_tag); !placed)
    return std::unexpected(placed.error());
  for (size_t i = 0; i < out.tags.size(); ++i) out.tags[i].T_object_tag = T_object_tag[i];
  return out;
}

std::optional<double> OppositeFaceSpacing(const TagLayout& nominal, const TagLayout& measured) {
  auto inward = [](const TagPlacement& t) { return t.T_object_tag.q * glm::dvec3(0, 0, 1); };
  double sum = 0;
  int pairs = 0;
  for (size_t i = 0; i < nominal.tags.size(); ++i)
    for (size_t j = i + 1; j < nominal.tags.size(); ++j) {
      if (glm::dot(inward(nominal.tags[i]), inward(nominal.tags[j])) > -0.99) continue;
      const TagPlacement* a = measured.Find(nominal.tags[i].id);
      const TagPlacement* b = measured.Find(nominal.tags[j].id);
      if (!a || !b || glm::dot(inward(*a), inward(*b)) > -0.99) continue;
      const glm::dvec3 axis = glm::normalize(inward(*a) - inward(*b));  // from a's face to b's
      sum += glm::dot(b->T_object_tag.p - a->T_object_tag.p, axis);
      ++pairs;
    }
  if (pairs == 0) return std::nullopt;
  return sum / pairs;
}

Result<void> CheckMeasuredLayout(const LayoutCalibration& result, const TagLayout& nominal,
                                 std::optional<double> can_size_m, const LayoutChecks& checks) {
  const std::string where = fmt::format("{} layout", nominal.name);
  std::vector<std::string> beyond;
  bool turned = false;  // a wrong tag size scales the layout but turns no tag
  for (const TagReport& t : result.tags)
    if (t.moved_mm > checks.max_change_mm || t.turned_deg > checks.max_change_deg) {
      turned = turned || t.turned_deg > checks.max_change_deg;
      beyond.push_back(
          fmt::format("tag {} moved {:.1f} mm, turned {:.1f} deg", t.id, t.moved_mm, t.turned_deg));
    }
  const std::optional<double> spacing =
      can_size_m ? OppositeFaceSpacing(nominal, result.layout) : std::nullopt;
  if (!turned && spacing && std::abs(*spacing / *can_size_m - 1) > checks.max_edge_error) {
    // A wrong tag size scales the whole measurement: the size that fits scales it back.
    const double scale = *can_size_m / *spacing;
    std::set<double> sizes;
    for (const TagPlacement& t : nominal.tags) sizes.insert(t.size_m);
    std::vector<std::string> fits;
    for (const TagPlacement& t : nominal.tags)
      if (sizes.size() > 1) fits.push_back(fmt::format("tag {} {:.4f}", t.id, t.size_m * scale));
    const std::string fit =
        sizes.size() == 1
            ? fmt::format(
                  "the tags are {:.1f} mm, not {:.1f} mm: set size_m = {:.4f} in the "
                  "layout",
                  1000 * *sizes.begin() * scale, 1000 * *sizes.begin(), *sizes.begin() * scale)
            : fmt::format("the sizes that fit are: {}", fmt::join(fits, ", "));
    return Fail(where,
                fmt::format("tags on opposite faces measure {:.2f} mm apart but the cube's edge is "
                            "{:.2f} mm (world.toml can_size_m, more than {:g} % off): the tag size "
                            "in the layout is wrong; {} (measure a printed tag's black square), or "
                            "the can's edge is not {:.2f} mm",
                            1000 * *spacing, 1000 * *can_size_m, 100 * checks.max_edge_error, fit,
                            1000 * *can_size_m));
  }
  if (beyond.empty()) return {};
  return Fail(
      where,
      fmt::format("{} from the nominal layout: more than a tag re-stuck by hand (limits {:g} "
                  "mm, {:g} deg: layout.toml [checks]). The tags probably sit elsewhere "
                  "than the layout says (other faces, other ids), or the layout is another "
                  "object's (a forgotten or wrong --config?)",
                  fmt::join(beyond, "; "), checks.max_change_mm, checks.max_change_deg));
}

std::string LayoutToml(const LayoutCalibration& result, const std::string& header) {
  // Positions to 0.1 um, quaternions to 1e-12: the solve's precision, not its rounding noise.
  auto rounded = [](double v, int digits) {
    const double scale = std::pow(10.0, digits);
    return std::round(v * scale) / scale;
  };
  TagLayout layout = result.layout;
  std::vector<std::string> notes;
  for (size_t i = 0; i < layout.tags.size(); ++i) {
    Pose& T = layout.tags[i].T_object_tag;
    const glm::dquat q = T.q.w < 0 ? -T.q : T.q;
    T = {{rounded(T.p.x, 7), rounded(T.p.y, 7), rounded(T.p.z, 7)},
         glm::dquat(rounded(q.w, 12), rounded(q.x, 12), rounded(q.y, 12), rounded(q.z, 12))};
    const TagReport& r = result.tags[i];
    notes.push_back(fmt::format(
        "{} views, RMS {:.2f} px (max {:.2f}); {:.2f} mm, {:.2f} deg from "
        "the nominal{}",
        r.views, r.rms_px, r.max_px, r.moved_mm, r.turned_deg, r.suspect ? "; SUSPECT" : ""));
  }
  return tracking::TagLayoutToml(layout, header, notes);
}

}  // namespace kobito::calibration
