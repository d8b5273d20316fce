#include "kobito/runtime/pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kobito/runtime/state_log.hpp"

namespace kobito::runtime {

Result<Pipeline> Pipeline::Create(const SimData& data, const PipelineOptions& options) {
  const std::string scenario(options.scenario);
  auto found = data.scenarios.Find(scenario);
  if (!found) return std::unexpected(found.error());
  auto run = sim::ScenarioRun::Create(data.world, data.character, data.scenarios, **found, {});
  if (!run) return std::unexpected(run.error());
  if (run->world().can_count() != 1 || run->world().can(0).mode != CanMode::kKinematic)
    return Fail(fmt::format("scenarios.toml: {}", scenario),
                "needs exactly one kinematic can, the tracked one");
  if (options.drive) run->mutable_world().EnableDrive(0, *options.drive);
  return Pipeline(data, std::move(*run), options.drive.has_value());
}

Pipeline::Pipeline(const SimData& data, sim::ScenarioRun run, bool drive)
    : data_(&data),
      run_(std::move(run)),
      poses_(data.animation),
      can_target_(run_.world().can(0).T_table_can),
      drive_(drive) {}

void Pipeline::Step(const tracking::TrackOutput& out, std::string* state_log_lines,
                    FrameTiming* timing) {
  if (!first_stamp_ns_) first_stamp_ns_ = out.stamp_ns;
  if (out.can) max_can_err_px_ = std::max(max_can_err_px_, out.can->err_px);
  sim::World& world = run_.mutable_world();
  const double t_s = double(out.stamp_ns - *first_stamp_ns_) * 1e-9;
  const std::int64_t until = std::llround(t_s * data_->world.tick_hz) + 1 - skipped_ticks_;
  auto ticks = std::max<std::int64_t>(0, until - world.tick());
  if (const auto most = std::llround(data_->world.max_catch_up_s * data_->world.tick_hz);
      ticks > most) {
    skipped_ticks_ += ticks - most;
    jumps_ = {jumps_.count + 1, double(skipped_ticks_) / data_->world.tick_hz};
    ticks = most;
  }
  const Pose from = can_target_;
  if (out.prop.ever_seen) can_target_ = out.prop.T_table_can;
  // The coupling decides on the frame before the ticks it covers, at its exposure.
  if (drive_)
    world.ObserveCan(0, {.t_s = t_s,
                         .T_table_can = out.prop.T_table_can,
                         .v_m_s = out.prop.v_m_s,
                         .tracked = out.prop.tracked,
                         .held = out.prop.held});
  for (std::int64_t k = 0; k < ticks; ++k) {
    const double f = double(k + 1) / double(ticks);
    world.SetCanTarget(0,
                       {glm::mix(from.p, can_target_.p, f), glm::slerp(from.q, can_target_.q, f)});
    const StampNs t0 = timing ? SteadyNowNs() : 0;
    world.Tick();
    const StampNs t1 = timing ? SteadyNowNs() : 0;
    poses_.Update(world);
    stats_.Observe(world);
    const StampNs t2 = timing ? SteadyNowNs() : 0;
    if (state_log_lines) {
      // A line that cannot be written (a NaN) is left out; the run goes on (refused()).
      if (auto line = StateLogLine(world, poses_)) {
        *state_log_lines += *line;
        *state_log_lines += '\n';
      } else if (refused_.count++ == 0)
        refused_.first = line.error();
    }
    if (timing) {
      timing->Add(Stage::kSim, t1 - t0);
      timing->Add(Stage::kAnimation, t2 - t1);
      if (state_log_lines) timing->Add(Stage::kLog, SteadyNowNs() - t2);
    }
  }
}

void ResetReporter::Observe(const Pipeline& pipeline, Logger& log, StampNs now_ns) {
  if (pipeline.jumps().count > 0 && !jump_reported_) {
    jump_reported_ = true;
    log.Warn(
        "a gap of more than {:.0f} s between frames (a camera outage, a gap in the track): the "
        "world jumped {:.3f} s ahead at {:.2f} s instead of catching up tick by tick; later "
        "jumps are counted at the end",
        pipeline.world().def().max_catch_up_s, pipeline.jumps().skipped_s,
        pipeline.world().time_s());
  }
  if (pipeline.refused().count > 0 && !refused_reported_) {
    refused_reported_ = true;
    log.Error(
        "{}: the line is left out of the state log, the run goes on; later ones are counted "
        "at the end",
        pipeline.refused().first->message());
  }
  const sim::ResetCounts& now = pipeline.world().resets();
  if (now.kobitos == reported_.kobitos && now.cans == reported_.cans) return;
  if (throttle_.Ready(now_ns)) FlushResets(pipeline.world(), log);
}

void ResetReporter::Flush(const Pipeline& pipeline, Logger& log) {
  FlushResets(pipeline.world(), log);
  if (const Pipeline::Jumps& jumps = pipeline.jumps(); jumps.count > 1)
    log.Warn("the world jumped over {} frame gaps, {:.3f} s in all", jumps.count, jumps.skipped_s);
  if (const Pipeline::Refused& refused = pipeline.refused(); refused.count > 1)
    log.Error("{} lines were left out of the state log in all", refused.count);
}

void ResetReporter::FlushResets(const sim::World& world, Logger& log) {
  const sim::ResetCounts& now = world.resets();
  if (now.kobitos == reported_.kobitos && now.cans == reported_.cans) return;
  log.Warn(
      "reset after a numerical blow-up or a fall off the table: {} Kobitos, {} cans at "
      "{:.2f} s (in all {} Kobitos, {} cans)",
      now.kobitos - reported_.kobitos, now.cans - reported_.cans, world.time_s(), now.kobitos,
      now.cans);
  reported_ = now;
}

}  // namespace kobito::runtime
