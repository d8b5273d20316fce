// The device side of the protocol as firmware would implement it (docs/prop-drive-protocol.md,
// "Device behaviour"), on a 1 ms control tick.
#include "kobito/propdrive/sim_device.hpp"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <limits>

#include "common.hpp"

namespace kobito::propdrive {
namespace {

namespace p = wire;
using detail::ClampLength;
using detail::Micro;
constexpr StampNs kTickNs = detail::kMs;

constexpr double kTickS = 0.001;
constexpr double kGravity = 9.81;

// prop_drive.toml's [sim] firmware, checked on load (major and minor 0..255).
p::FirmwareVersion Firmware(const SimDeviceDef& def) {
  return {std::uint8_t(def.firmware[0]), std::uint8_t(def.firmware[1]),
          std::uint16_t(def.firmware[2])};
}

}  // namespace

SimPropDevice::SimPropDevice(const SimDeviceDef& def, double can_mass_kg)
    : def_(def), can_mass_kg_(can_mass_kg) {
  stage_.p_m = (def.travel_min_m + def.travel_max_m) / 2.0;
  target_m_ = stage_.p_m;
  can_.p_xz_m = magnet_xz_m();
}

glm::dvec2 SimPropDevice::magnet_xz_m() const { return def_.T_table_stage.ToTable(stage_.p_m); }

int SimPropDevice::stop_ms() const {
  return int(std::ceil(1000.0 * def_.speed_m_s / def_.accel_m_s2)) + 2;
}

void SimPropDevice::PowerCycle() {
  decoder_.Reset();
  out_head_ = out_size_ = 0;
  tx_seq_ = 0;
  origin_ns_.reset();
  time_ms_ = 0;
  session_ = telemetry_on_ = false;
  rejected_ = 0;
  braking_ = false;
  stage_.v_m_s = glm::dvec2(0.0);
  stage_.magnet_on = false;
  stage_.faults = 0;
  stage_.state = p::DeviceState::kIdle;
  target_m_ = stage_.p_m;
  target_v_m_s_ = glm::dvec2(0.0);
  speed_limit_ = accel_limit_ = 0.0;
}

void SimPropDevice::PlaceCan(glm::dvec2 p_xz_m, double yaw_rad) {
  can_.p_xz_m = p_xz_m;
  can_.v_xz_m_s = glm::dvec2(0.0);
  can_.yaw_rad = yaw_rad;
}

void SimPropDevice::HoldCan(bool held) {
  can_.held = held;
  if (held) can_.v_xz_m_s = glm::dvec2(0.0);
}

void SimPropDevice::AdvanceTo(StampNs now_ns) {
  if (!origin_ns_) origin_ns_ = now_ns - time_ms_ * kTickNs;
  while ((now_ns - *origin_ns_) / kTickNs > time_ms_) Step();
}

void SimPropDevice::Receive(std::span<const std::uint8_t> bytes) {
  const std::uint64_t rejected_before = decoder_.counters().rejected_total();
  while (auto f = decoder_.Next(bytes)) Handle(*f);
  rejected_ = std::uint16_t(rejected_ + (decoder_.counters().rejected_total() - rejected_before));
}

std::size_t SimPropDevice::Transmit(std::span<std::uint8_t> out) {
  const std::size_t n = std::min(out.size(), out_size_);
  for (std::size_t i = 0; i < n; ++i) out[i] = out_[(out_head_ + i) % out_.size()];
  out_head_ = (out_head_ + n) % out_.size();
  out_size_ -= n;
  return n;
}

void SimPropDevice::Send(const p::Message& m) {
  std::array<std::uint8_t, p::kMaxFrameBytes> frame;
  const std::size_t n = p::EncodeFrame(m, ++tx_seq_, frame);
  // A full IN queue (nobody reading) drops whole frames, as firmware would.
  if (out_size_ + n > out_.size()) return;
  for (std::size_t i = 0; i < n; ++i) out_[(out_head_ + out_size_ + i) % out_.size()] = frame[i];
  out_size_ += n;
}

void SimPropDevice::Brake() {
  braking_ = true;
  target_v_m_s_ = glm::dvec2(0.0);
}

void SimPropDevice::Handle(const p::Frame& f) {
  const bool hello = std::holds_alternative<p::Hello>(f.message);
  if (!session_ && !hello) return;  // outside a session only HELLO counts
  last_host_ms_ = time_ms_;
  ack_seq_ = f.seq;
  std::visit(
      [this](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, p::Hello>) {
          session_ = telemetry_on_ = true;
          stage_.faults &= std::uint16_t(~(p::kFaultWatchdog | p::kFaultDriver));
          telemetry_period_ms_ = std::clamp<int>(m.telemetry_period_ms, 5, 1000);
          next_telemetry_ms_ = time_ms_ + telemetry_period_ms_;
          if (!braking_) {
            target_m_ = stage_.p_m;
            target_v_m_s_ = glm::dvec2(0.0);
          }
          speed_limit_ = def_.speed_m_s;
          accel_limit_ = def_.accel_m_s2;
          Send(p::HelloReply{.firmware = Firmware(def_),
                             .watchdog_ms = std::uint16_t(def_.watchdog_ms),
                             .stop_ms = std::uint16_t(stop_ms()),
                             .telemetry_period_ms = std::uint16_t(telemetry_period_ms_),
                             .travel_min_x_um = Micro(def_.travel_min_m.x),
                             .travel_min_y_um = Micro(def_.travel_min_m.y),
                             .travel_max_x_um = Micro(def_.travel_max_m.x),
                             .travel_max_y_um = Micro(def_.travel_max_m.y),
                             .max_speed_um_s = std::uint32_t(Micro(def_.speed_m_s)),
                             .max_accel_um_s2 = std::uint32_t(Micro(def_.accel_m_s2))});
        } else if constexpr (std::is_same_v<T, p::SetTarget>) {
          const glm::dvec2 wanted{m.x_um * 1e-6, m.y_um * 1e-6};
          target_m_ = glm::clamp(wanted, def_.travel_min_m, def_.travel_max_m);
          if (target_m_ != wanted)
            stage_.faults |= p::kFaultTravel;
          else
            stage_.faults &= std::uint16_t(~p::kFaultTravel);
          target_v_m_s_ = {m.vx_um_s * 1e-6, m.vy_um_s * 1e-6};
          target_ms_ = time_ms_;
          speed_limit_ = m.speed_limit_um_s * 1e-6;
          accel_limit_ = m.accel_limit_um_s2 * 1e-6;
          braking_ = false;
        } else if constexpr (std::is_same_v<T, p::Magnet>) {
          stage_.magnet_on = m.on;
        } else if constexpr (std::is_same_v<T, p::Stop>) {
          Brake();
        }  // Heartbeat: only restarts the watchdog
      },
      f.message);
}

void SimPropDevice::Step() {
  ++time_ms_;
  if (session_ && time_ms_ - last_host_ms_ > def_.watchdog_ms) {
    session_ = false;
    stage_.faults |= p::kFaultWatchdog;
    stage_.magnet_on = false;
    Brake();
  }

  glm::dvec2& v = stage_.v_m_s;
  if (braking_) {
    // Emergency-style stop: full deceleration along the motion, then hold where it ended.
    const double speed = glm::length(v), dv = def_.accel_m_s2 * kTickS;
    if (speed <= dv) {
      v = glm::dvec2(0.0);
      braking_ = false;
      target_m_ = stage_.p_m;
    } else {
      v *= 1.0 - dv / speed;
    }
  } else {
    // Position servo with feed-forward: the reference moves with the target's velocity; the
    // error at the start of the tick closes with time constant lag_s, slowing to stop on the
    // reference at half the deceleration.
    const std::int64_t age_ms = time_ms_ - 1 - target_ms_;
    const glm::dvec2 feed = age_ms <= p::kExtrapolateMs ? target_v_m_s_ : glm::dvec2(0.0);
    const double ahead_s = double(std::min<std::int64_t>(age_ms, p::kExtrapolateMs)) * 1e-3;
    const glm::dvec2 ref =
        glm::clamp(target_m_ + target_v_m_s_ * ahead_s, def_.travel_min_m, def_.travel_max_m);
    const double v_max = std::min(speed_limit_, def_.speed_m_s);
    const double a_max = std::min(accel_limit_, def_.accel_m_s2);
    const glm::dvec2 e = ref - stage_.p_m;
    const double d = glm::length(e);
    glm::dvec2 u = feed;
    if (d > 0) u += e * (std::min(d / def_.lag_s, std::sqrt(a_max * d)) / d);
    u = ClampLength(u, v_max);
    v += ClampLength(u - v, a_max * kTickS);
  }
  const glm::dvec2 moved = stage_.p_m + v * kTickS;
  stage_.p_m = glm::clamp(moved, def_.travel_min_m, def_.travel_max_m);
  if (stage_.p_m.x != moved.x) v.x = 0;  // end stop
  if (stage_.p_m.y != moved.y) v.y = 0;

  const bool moving = glm::length(v) > def_.rest_m_s;
  stage_.state = braking_    ? p::DeviceState::kStopping
                 : !session_ ? p::DeviceState::kIdle
                 : moving    ? p::DeviceState::kMoving
                             : p::DeviceState::kReady;
  StepCan(kTickS);

  if (telemetry_on_ && time_ms_ >= next_telemetry_ms_) {
    next_telemetry_ms_ += telemetry_period_ms_;
    Send(p::Telemetry{.time_ms = std::uint32_t(time_ms_),
                      .x_um = Micro(stage_.p_m.x),
                      .y_um = Micro(stage_.p_m.y),
                      .vx_um_s = Micro(v.x),
                      .vy_um_s = Micro(v.y),
                      .magnet_on = stage_.magnet_on,
                      .state = stage_.state,
                      .faults = stage_.faults,
                      .ack_seq = ack_seq_,
                      .firmware = Firmware(def_),
                      .rejected_frames = rejected_});
  }
}

void SimPropDevice::StepCan(double dt) {
  can_.on_magnet = false;
  if (can_.held) return;
  const glm::dvec2 magnet = magnet_xz_m();
  const glm::dvec2 offset = magnet - can_.p_xz_m;
  glm::dvec2 pull(0.0);
  double normal_n = can_mass_kg_ * kGravity;
  if (stage_.magnet_on && glm::length(offset) <= def_.magnet_range_m) {
    can_.on_magnet = true;
    const glm::dvec2 relative_v = def_.T_table_stage.VelocityToTable(stage_.v_m_s) - can_.v_xz_m_s;
    pull = ClampLength(def_.magnet_stiffness_n_m * offset + def_.magnet_damping_n_s_m * relative_v,
                       def_.magnet_max_force_n);
    normal_n += def_.magnet_pull_n;
  }
  // Coulomb friction: sticks while the pull is below it, else opposes the sliding.
  const double friction_n = def_.can_friction * normal_n;
  glm::dvec2& v = can_.v_xz_m_s;
  const double speed = glm::length(v);
  if (speed == 0.0) {
    const double f = glm::length(pull);
    if (f <= friction_n) return;
    v += pull * ((1.0 - friction_n / f) / can_mass_kg_ * dt);
  } else {
    const glm::dvec2 next = v + (pull - v * (friction_n / speed)) * (dt / can_mass_kg_);
    // Friction alone may stop the can but never push it back.
    v = glm::dot(next, v) <= 0.0 && glm::length(pull) <= friction_n ? glm::dvec2(0.0) : next;
  }
  can_.p_xz_m += v * dt;
}

}  // namespace kobito::propdrive
