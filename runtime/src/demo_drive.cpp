#include "kobito/runtime/demo_drive.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>

namespace kobito::runtime {
namespace {

// The driver's turns between frames: the device's own step, so every command period and
// telemetry falls on time.
constexpr StampNs kTurnNs = 1'000'000;

double YawOf(const glm::dquat& q) {
  const glm::dvec3 x = q * glm::dvec3(1, 0, 0);
  return std::atan2(-x.z, x.x);  // about y: x turns towards -z
}

}  // namespace

Result<std::unique_ptr<DemoDrive>> DemoDrive::Create(const std::filesystem::path& prop_drive_file,
                                                     const WorldDef& world, const Pose& T_table_can,
                                                     Logger& log, FaultInjector* faults) {
  auto config = LoadPropDriveDef(prop_drive_file);
  if (!config) return std::unexpected(config.error());
  auto workspace = propdrive::WorkspaceFromTable(world.table_size_m, config->drive.margin_m);
  if (!workspace) return std::unexpected(workspace.error());
  std::unique_ptr<DemoDrive> d(new DemoDrive());
  d->can_size_m_ = world.can_size_m;
  d->T_table_stage_ = config->sim.T_table_stage;
  DemoDrive* self = d.get();
  d->bus_ = std::make_unique<propdrive::SimPropBus>(
      config->sim, world.can_mass_kg,
      propdrive::SimBusOptions{.clock = [self] { return self->now_ns_; }});
  d->bus_->PlaceCan({T_table_can.p.x, T_table_can.p.z}, YawOf(T_table_can.q));
  d->can_ = T_table_can;
  std::unique_ptr<propdrive::PropTransport> transport = d->bus_->Transport();
  if (faults)
    transport = std::make_unique<FaultyPropTransport>(std::move(transport), *faults,
                                                      [self] { return self->now_ns_; });
  auto drive = propdrive::PropDrive::Start(
      config->drive, *workspace, config->sim.T_table_stage, std::move(transport),
      propdrive::PropDrive::Threading::kCallerSteps, LoggerPropLog(log));
  if (!drive) return std::unexpected(drive.error());
  d->loop_ =
      std::make_unique<PropLoop>(std::move(*drive), *workspace, [self] { return self->now_ns_; });
  return d;
}

const Pose& DemoDrive::Film(DemoWorld& world, double t_s, std::span<const Pose> T_table_kobitos) {
  const auto t_ns = StampNs(std::llround(t_s * 1e9));
  while (now_ns_ < t_ns) {
    now_ns_ = std::min(now_ns_ + kTurnNs, t_ns);
    loop_->drive().Step(now_ns_);
  }
  const propdrive::SimCan real = bus_->can();
  world.MovedOnTable({{real.p_xz_m.x, can_size_m_ / 2, real.p_xz_m.y},
                      glm::angleAxis(real.yaw_rad, glm::dvec3(0, 1, 0))});
  can_ = world.Update(t_s, T_table_kobitos);
  const bool held = world.holder() != CanHolder::kTable;
  // Held, the device's can goes with the hand; put down, it rests where the hand left it.
  if (held || held_) bus_->PlaceCan({can_.p.x, can_.p.z}, YawOf(can_.q));
  if (held != held_) bus_->HoldCan(held);
  held_ = held;
  return can_;
}

}  // namespace kobito::runtime
