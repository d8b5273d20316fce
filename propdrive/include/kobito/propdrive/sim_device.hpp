// The simulated prop drive (docs/prop-drive.md, "Simulated device"): the device side of
// docs/prop-drive-protocol.md byte for byte, an XY stage with speed and acceleration limits and a
// first-order lag, and a magnet that drags the can over the table with friction. SimPropBus
// (sim_bus.hpp) plugs it into the driver in-process.
//
// SimPropDevice is deterministic: the same bytes at the same AdvanceTo() times give the same
// bytes back and the same motion.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <glm/vec2.hpp>
#include <memory>
#include <optional>
#include <span>

#include "kobito/config/types.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/propdrive/protocol.hpp"
#include "kobito/propdrive/transport.hpp"

namespace kobito::propdrive {

struct SimStage {
  glm::dvec2 p_m{0.0};  // stage frame
  glm::dvec2 v_m_s{0.0};
  bool magnet_on = false;
  std::uint16_t faults = 0;  // wire::FaultFlag bits
  wire::DeviceState state = wire::DeviceState::kIdle;
};

// The can on the table top, table frame.
struct SimCan {
  glm::dvec2 p_xz_m{0.0};
  glm::dvec2 v_xz_m_s{0.0};
  double yaw_rad = 0.0;    // about the table's y axis; the magnet does not turn it
  bool held = false;       // a visitor holds it: it does not move
  bool on_magnet = false;  // the magnet is on and within range: it pulls the can
};

class SimPropDevice {
 public:
  // Starts powered up, unconnected, at the travel's centre with the can on top of the magnet.
  SimPropDevice(const SimDeviceDef& def, double can_mass_kg);

  // Runs the device to `now_ns` in whole 1 ms steps (the first call after power-up only sets the
  // clock). Telemetry falls due on the device's own clock.
  void AdvanceTo(StampNs now_ns);
  // Bytes from the host (bulk OUT), handled at the device's current time.
  void Receive(std::span<const std::uint8_t> bytes);
  // Moves queued bytes for the host (bulk IN) into `out`; returns how many.
  std::size_t Transmit(std::span<std::uint8_t> out);
  // Unplugged and plugged in again: no session, magnet off, stage at rest where it was.
  void PowerCycle();

  void PlaceCan(glm::dvec2 p_xz_m, double yaw_rad);
  void HoldCan(bool held);  // a visitor holds the can still (or lets go)

  const SimStage& stage() const { return stage_; }
  const SimCan& can() const { return can_; }
  // The magnet's position on the table top (through def.T_table_stage).
  glm::dvec2 magnet_xz_m() const;
  const wire::DecoderCounters& received() const { return decoder_.counters(); }
  std::int64_t time_ms() const { return time_ms_; }
  // The time after a watchdog trip within which the stage is at rest (HELLO_REPLY stop_ms).
  int stop_ms() const;
  const SimDeviceDef& def() const { return def_; }

 private:
  void Step();  // one millisecond
  void StepCan(double dt);
  void Handle(const wire::Frame& f);
  void Send(const wire::Message& m);
  void Brake();

  SimDeviceDef def_;
  double can_mass_kg_;
  wire::FrameDecoder decoder_{wire::Receiver::kDevice};
  std::array<std::uint8_t, 4096> out_{};  // ring buffer towards the host
  std::size_t out_head_ = 0, out_size_ = 0;
  std::uint32_t tx_seq_ = 0;
  std::optional<StampNs> origin_ns_;
  std::int64_t time_ms_ = 0;
  bool session_ = false;
  bool telemetry_on_ = false;  // since the first HELLO after power-up
  std::int64_t last_host_ms_ = 0;
  std::int64_t next_telemetry_ms_ = 0;
  int telemetry_period_ms_ = 10;
  std::uint32_t ack_seq_ = 0;
  std::uint16_t rejected_ = 0;
  // The reference the stage follows: target + velocity * (time since received, up to 100 ms).
  glm::dvec2 target_m_{0.0}, target_v_m_s_{0.0};
  std::int64_t target_ms_ = 0;
  double speed_limit_ = 0.0, accel_limit_ = 0.0;
  bool braking_ = false;
  SimStage stage_;
  SimCan can_;
};

}  // namespace kobito::propdrive
