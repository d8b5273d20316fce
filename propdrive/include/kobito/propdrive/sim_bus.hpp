// The simulated USB bus (docs/prop-drive.md, "Simulated device"): SimPropBus plugs the simulated
// device (sim_device.hpp) into the driver in-process through the same PropTransport seam as
// libusb, with faults to inject: unplug/replug, lost, corrupted and delayed bytes, and stalled
// transfers.
#pragma once

#include <cstdint>
#include <functional>
#include <glm/vec2.hpp>
#include <memory>

#include "kobito/config/prop_drive_def.hpp"
#include "kobito/config/types.hpp"
#include "kobito/propdrive/sim_device.hpp"
#include "kobito/propdrive/transport.hpp"

namespace kobito::propdrive {

// Faults on the simulated USB link, each direction.
struct SimLinkFaults {
  double drop_rate = 0.0;     // share of bytes lost
  double corrupt_rate = 0.0;  // share of bytes with one bit flipped
  int delay_ms = 0;           // latency
};

struct SimBusOptions {
  PropDeviceInfo identity{.vid = 0x1209, .pid = 0x0001, .serial = "SIM-0001", .port = "sim 1"};
  bool hotplug = true;  // false: the driver has to poll Enumerate
  // Simulated time: the device runs to clock() at each transport call and transfers never wait.
  // Without a clock: the steady clock, and reads and event polls wait up to their timeouts.
  std::function<StampNs()> clock;
  std::uint64_t seed = 1;  // for the drop and corrupt draws
};

namespace detail {
struct SimBusShared;
}

// One simulated USB bus with the device on it. Its transports and the test thread may use it at
// the same time (it has a mutex).
class SimPropBus {
 public:
  SimPropBus(const SimDeviceDef& def, double can_mass_kg, const SimBusOptions& options);
  ~SimPropBus();

  // A transport on this bus for the driver (it shares the bus, which it keeps alive).
  std::unique_ptr<PropTransport> Transport();

  // Unplugging cuts the link (transfers fail with kNoDevice) and the device's power; plugging in
  // again powers it up afresh. Hotplug events follow when enabled.
  void Plug(bool plugged);
  void SetFaults(const SimLinkFaults& faults);
  // While stalled every transfer blocks, ignoring its timeout (a hung USB stack; steady clock
  // only). WaitUntilStalled() returns once a transfer is blocked that way.
  void Stall(bool stalled);
  void WaitUntilStalled();
  int blocked_transfers() const;  // transfers blocked in a stall right now
  // Runs the device to `now_ns` without a transfer (a host that stopped talking).
  void AdvanceTo(StampNs now_ns);

  // A copy of the device's state, and access for scripted visitors.
  SimStage stage() const;
  SimCan can() const;
  wire::DecoderCounters device_received() const;
  int stop_ms() const;
  void PlaceCan(glm::dvec2 p_xz_m, double yaw_rad);
  void HoldCan(bool held);

 private:
  std::shared_ptr<detail::SimBusShared> shared_;
};

}  // namespace kobito::propdrive
