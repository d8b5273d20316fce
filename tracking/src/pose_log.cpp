#include "kobito/tracking/pose_log.hpp"

#include <fmt/format.h>

#include "kobito/config/json_writer.hpp"

namespace kobito::tracking {
namespace {

using json::Json;

Json Vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// {"p": [..], "q": [..]}; q and -q are the same rotation, the log shows the one with w >= 0.
Json PQ(const Pose& T) {
  const glm::dquat q = T.q.w < 0 ? -T.q : T.q;
  return {{"p", Vec(T.p)}, {"q", {q.w, q.x, q.y, q.z}}};
}

}  // namespace

Result<std::string> PoseLogLine(const TrackOutput& out, double t_s,
                                const std::optional<SceneTruth>& truth) {
  Json line = {{"t", t_s}, {"frame", out.frame}, {"stamp_ns", out.stamp_ns}};
  const PropState& prop = out.prop;
  if (prop.ever_seen) {
    Json can = PQ(prop.T_table_can);
    can["v"] = Vec(prop.v_m_s);
    can["w"] = Vec(prop.w_rad_s);
    can["tracked"] = prop.tracked;
    can["held"] = prop.held;
    can["tags"] = out.can ? out.can->tags : 0;
    can["err_px"] = out.can ? out.can->err_px : 0.0;
    if (out.T_table_can_measured) can["measured"] = PQ(*out.T_table_can_measured);
    line["can"] = std::move(can);
  }
  if (out.camera_known) {
    Json camera = PQ(out.T_table_camera);
    camera["tags"] = out.table ? out.table->tags : 0;
    camera["err_px"] = out.table ? out.table->err_px : 0.0;
    line["camera"] = std::move(camera);
  }
  if (truth)
    line["truth"] = {{"can", PQ(truth->T_table_can)}, {"camera", PQ(truth->T_table_camera)}};
  return json::Write(line, {.layout = json::Layout::kSpaced},
                     fmt::format("the pose log: frame {}", out.frame));
}

}  // namespace kobito::tracking
