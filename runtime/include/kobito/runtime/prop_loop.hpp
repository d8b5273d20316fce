// The prop drive in the installation's loop (docs/prop-coupling.md, "What the runtime calls";
// docs/prop-drive.md): after each frame's Pipeline::Step, the coupling's virtual can becomes the
// driver's target (magnet on while driving; the tracked can itself, magnet off, while yielded;
// nothing while the can is not tracked). `kobito demo` runs it on a simulated device stepped on the
// demo's clock (demo_drive.hpp), `kobito run` on the USB stage with the driver's own thread.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/propdrive/libusb_transport.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/sim/prop_coupling.hpp"

namespace kobito::runtime {

struct FrameResult;

// The frame loop's last installation sink (frame_loop.hpp).
class PropLoop {
 public:
  // Commands `drive` within `workspace`; `now_ns` is the clock of the frames' stamps (the
  // tracking's age is measured against it).
  PropLoop(std::unique_ptr<propdrive::PropDrive> drive, const propdrive::Workspace& workspace,
           std::function<StampNs()> now_ns);

  // The pipeline's coupling for this drive (PipelineOptions::drive): the virtual can goes no
  // farther than the stage can take the real one.
  sim::DriveReach reach() const { return reach_; }

  // After the frame's Pipeline::Step (a pipeline with reach()'s coupling).
  void Command(const FrameResult& result);

  propdrive::PropDrive& drive() { return *drive_; }
  const propdrive::PropDrive& drive() const { return *drive_; }

 private:
  std::unique_ptr<propdrive::PropDrive> drive_;
  sim::DriveReach reach_;
  std::function<StampNs()> now_ns_;
};

// The driver's lines into the installation's log, "prop drive: ..." (from any thread).
propdrive::PropLog LoggerPropLog(Logger& log);

using PropTransportOpener = std::function<Result<std::unique_ptr<propdrive::PropTransport>>()>;

// `kobito run`'s drive: the stage found by prop_drive.toml's VID/PID/serial, on the driver's own
// thread, mapped onto the table by `T_table_stage` (the site calibration's [actuator]). Without a
// transform, or when USB cannot start, null: the run is visual-only and the log says so once;
// without the device the driver says so itself and keeps looking for it. Fails on a bad
// prop_drive.toml or transform.
Result<std::unique_ptr<PropLoop>> StartLivePropLoop(
    const std::filesystem::path& prop_drive_file, const WorldDef& world,
    const std::optional<Pose>& T_table_stage, Logger& log,
    const PropTransportOpener& open_transport = propdrive::OpenLibusbTransport);

}  // namespace kobito::runtime
