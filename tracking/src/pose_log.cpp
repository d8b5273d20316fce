#include "kobito/tracking/pose_log.hpp"

#include <fmt/format.h>

namespace kobito::tracking {
namespace {

// q and -q are the same rotation; the log shows the one with w >= 0.
std::string PQ(const Pose& T) {
  const glm::dquat q = T.q.w < 0 ? -T.q : T.q;
  return fmt::format(R"("p": [{}, {}, {}], "q": [{}, {}, {}, {}])", T.p.x, T.p.y, T.p.z, q.w, q.x,
                     q.y, q.z);
}

}  // namespace

std::string PoseLogLine(const TrackOutput& out, double t_s,
                        const std::optional<SceneTruth>& truth) {
  std::string line =
      fmt::format(R"({{"t": {}, "frame": {}, "stamp_ns": {})", t_s, out.frame, out.stamp_ns);
  const PropState& prop = out.prop;
  if (prop.ever_seen) {
    line += fmt::format(
        R"(, "can": {{{}, "v": [{}, {}, {}], "w": [{}, {}, {}], "tracked": {}, "held": {}, )"
        R"("tags": {}, "err_px": {})",
        PQ(prop.T_table_can), prop.v_m_s.x, prop.v_m_s.y, prop.v_m_s.z, prop.w_rad_s.x,
        prop.w_rad_s.y, prop.w_rad_s.z, prop.tracked, prop.held, out.can ? out.can->tags : 0,
        out.can ? out.can->err_px : 0.0);
    if (out.T_table_can_measured)
      line += fmt::format(R"(, "measured": {{{}}})", PQ(*out.T_table_can_measured));
    line += "}";
  }
  if (out.camera_known) {
    line += fmt::format(R"(, "camera": {{{}, "tags": {}, "err_px": {}}})", PQ(out.T_table_camera),
                        out.table ? out.table->tags : 0, out.table ? out.table->err_px : 0.0);
  }
  if (truth) {
    line += fmt::format(R"(, "truth": {{"can": {{{}}}, "camera": {{{}}}}})", PQ(truth->T_table_can),
                        PQ(truth->T_table_camera));
  }
  line += "}";
  return line;
}

}  // namespace kobito::tracking
