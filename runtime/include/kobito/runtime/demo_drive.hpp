// `kobito demo`'s real can (docs/demo.md, "The prop drive"): the simulated prop device under the
// table (kobito/propdrive/sim_bus.hpp) whose magnet drags the can the synthetic camera films,
// commanded by the same driver and PropLoop as `kobito run`'s stage. The device and the driver run
// on the demo's frame clock, so the demo stays deterministic. While the scripted visitor or the
// pointer has the can, their pose rules and the device is told the can is held, so its magnet does
// not fight the hand.
#pragma once

#include <filesystem>
#include <memory>
#include <span>

#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/sim_bus.hpp"
#include "kobito/runtime/demo_world.hpp"
#include "kobito/runtime/faults.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/prop_loop.hpp"

namespace kobito::runtime {

class DemoDrive {
 public:
  // The device from `prop_drive_file`'s [sim], mounted as the driver believes (no calibration
  // error), the can at `T_table_can` (the demo world's start); its PropLoop on the demo's clock.
  // With `faults`, the driver's link to the device is a FaultyPropTransport on the demo's clock.
  static Result<std::unique_ptr<DemoDrive>> Create(const std::filesystem::path& prop_drive_file,
                                                   const WorldDef& world, const Pose& T_table_can,
                                                   Logger& log, FaultInjector* faults = nullptr);

  // Before the camera films the frame at `t_s` (non-decreasing): runs the device and the driver up
  // to it, then the demo world (DemoWorld::Update), and returns where the can is: the visitor's or
  // the pointer's pose while they have it, else where the magnet left it.
  const Pose& Film(DemoWorld& world, double t_s, std::span<const Pose> T_table_kobitos);
  // The frame loop's prop-drive sink.
  PropLoop& loop() { return *loop_; }

  propdrive::SimCan can() const { return bus_->can(); }  // the real can
  propdrive::SimStage stage() const { return bus_->stage(); }
  glm::dvec2 magnet_xz_m() const { return T_table_stage_.ToTable(bus_->stage().p_m); }
  const propdrive::PropDrive& drive() const { return loop_->drive(); }

 private:
  DemoDrive() = default;
  double can_size_m_ = 0.0;
  StageTransform T_table_stage_;  // the device's mount
  StampNs now_ns_ = 0;            // the device's and the driver's clock: the demo's frame time
  std::unique_ptr<propdrive::SimPropBus> bus_;
  std::unique_ptr<PropLoop> loop_;
  bool held_ = false;
  Pose can_;
};

}  // namespace kobito::runtime
