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
#include "kobito/runtime/pipeline.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {

class PropLoop {
 public:
  // Enables the coupling of the pipeline's tracked can (Pipeline::EnableDrive) and commands
  // `drive` from it. Keeps a reference to `pipeline`.
  PropLoop(Pipeline& pipeline, std::unique_ptr<PropDrive> drive, const Workspace& workspace);

  // After Pipeline::Step of the frame `out` came from; `now_ns` on the clock of the frames'
  // stamps (the tracking's age is measured against it).
  void Command(const tracking::TrackOutput& out, StampNs now_ns);

  PropDrive& drive() { return *drive_; }
  const PropDrive& drive() const { return *drive_; }

 private:
  Pipeline* pipeline_;
  std::unique_ptr<PropDrive> drive_;
};

// The driver's lines into the installation's log, "prop drive: ..." (from any thread).
PropLog LoggerPropLog(Logger& log);

using PropTransportOpener = std::function<Result<std::unique_ptr<PropTransport>>()>;

// `kobito run`'s drive: the stage found by prop_drive.toml's VID/PID/serial, on the driver's own
// thread, mapped onto the table by `T_table_stage` (the site calibration's [actuator]). Without a
// transform, or when USB cannot start, null: the run is visual-only and the log says so once;
// without the device the driver says so itself and keeps looking for it. Fails on a bad
// prop_drive.toml or transform.
Result<std::unique_ptr<PropLoop>> StartLivePropLoop(
    const std::filesystem::path& prop_drive_file, const WorldDef& world,
    const std::optional<Pose>& T_table_stage, Pipeline& pipeline, Logger& log,
    const PropTransportOpener& open_transport = OpenLibusbTransport);

}  // namespace kobito::runtime
