// The simulated device (docs/prop-drive.md, "Simulated device") driven byte by byte the way a
// host would: HELLO, targets, magnet; its limits, its watchdog, and the can its magnet drags.
#include "kobito/propdrive/sim_device.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "kobito/config/data_dir.hpp"

namespace kobito::propdrive {
namespace {

namespace p = wire;
constexpr StampNs kMs = 1'000'000;

SimDeviceDef DefaultSim() {
  auto config = LoadPropDriveDef(DefaultDataDir() / "prop_drive.toml");
  EXPECT_TRUE(config) << config.error().message();
  return config ? config->sim : SimDeviceDef{};
}

// A scripted host: sends frames, reads back what the device says, in simulated milliseconds.
class Host {
 public:
  explicit Host(const SimDeviceDef& def) : device(def, 0.05) { device.AdvanceTo(0); }

  void Send(const p::Message& m) {
    std::array<std::uint8_t, p::kMaxFrameBytes> buf;
    const std::size_t n = p::EncodeFrame(m, ++seq, buf);
    device.Receive(std::span(buf.data(), n));
  }
  // Runs to `t_ms`, collecting the device's frames.
  void RunTo(std::int64_t t_ms) {
    device.AdvanceTo(t_ms * kMs);
    std::array<std::uint8_t, 512> buf;
    while (std::size_t n = device.Transmit(buf)) {
      std::span<const std::uint8_t> in(buf.data(), n);
      while (auto f = decoder.Next(in)) {
        if (auto* t = std::get_if<p::Telemetry>(&f->message)) telemetry.push_back(*t);
        if (auto* h = std::get_if<p::HelloReply>(&f->message)) reply = *h;
      }
    }
  }
  // Runs to `t_ms` sending a heartbeat-carrying target every 10 ms, as the driver does.
  void Stream(std::int64_t t_ms, const p::SetTarget& target) {
    for (std::int64_t t = device.time_ms(); t < t_ms; t += 10) {
      Send(target);
      RunTo(std::min(t + 10, t_ms));
    }
  }

  SimPropDevice device;
  p::FrameDecoder decoder{p::Receiver::kHost};
  std::uint32_t seq = 0;
  std::vector<p::Telemetry> telemetry;
  std::optional<p::HelloReply> reply;
};

p::SetTarget Target(double x_m, double y_m, double speed = 0.3, double accel = 1.5) {
  return {.x_um = std::int32_t(x_m * 1e6),
          .y_um = std::int32_t(y_m * 1e6),
          .speed_limit_um_s = std::uint32_t(speed * 1e6),
          .accel_limit_um_s2 = std::uint32_t(accel * 1e6)};
}

TEST(PropSimDevice, SaysNothingBeforeHelloThenRepliesAndReports) {
  Host host(DefaultSim());
  host.RunTo(100);
  EXPECT_TRUE(host.telemetry.empty());
  host.Send(p::Hello{20});
  host.RunTo(201);
  ASSERT_TRUE(host.reply);
  EXPECT_EQ(host.reply->watchdog_ms, 200);
  EXPECT_EQ(host.reply->telemetry_period_ms, 20);
  EXPECT_EQ(host.reply->firmware, (p::FirmwareVersion{0, 1, 0}));
  EXPECT_EQ(host.reply->travel_max_x_um, 600000);
  EXPECT_EQ(host.telemetry.size(), 5u);  // every 20 ms from t = 120
  EXPECT_EQ(host.telemetry.back().ack_seq, 1u);
  EXPECT_EQ(host.telemetry.back().state, p::DeviceState::kReady);
  EXPECT_EQ(host.decoder.counters().rejected_total(), 0u);
}

TEST(PropSimDevice, MovesToATargetWithinItsLimits) {
  const SimDeviceDef def = DefaultSim();
  Host host(def);
  host.Send(p::Hello{10});
  host.RunTo(10);
  const double speed = 0.2, accel = 1.0;
  glm::dvec2 v_prev(0.0);
  double top_speed = 0, top_accel = 0;
  for (std::int64_t t = 10; t < 3000; t += 10) {
    host.Send(Target(0.25, -0.1, speed, accel));
    for (std::int64_t ms = t + 1; ms <= t + 10; ++ms) {
      host.RunTo(ms);
      const glm::dvec2 v = host.device.stage().v_m_s;
      top_speed = std::max(top_speed, glm::length(v));
      top_accel = std::max(top_accel, glm::length(v - v_prev) / 1e-3);
      v_prev = v;
    }
  }
  EXPECT_LT(glm::length(host.device.stage().p_m - glm::dvec2(0.25, -0.1)), 1e-5);  // 10 µm
  EXPECT_LE(top_speed, speed + 1e-12);
  EXPECT_LE(top_accel, accel * (1 + 1e-9));
  EXPECT_GT(top_speed, 0.95 * speed);  // 0.27 m is long enough to reach the limit
  const p::Telemetry& last = host.telemetry.back();
  EXPECT_EQ(last.x_um, 250000);
  EXPECT_EQ(last.y_um, -100000);
  EXPECT_EQ(last.state, p::DeviceState::kReady);
}

TEST(PropSimDevice, FollowsAMovingTargetWithTheLagOfItsServo) {
  const SimDeviceDef def = DefaultSim();
  Host host(def);
  host.Send(p::Hello{10});
  // A setpoint sweeping at 0.1 m/s with its velocity as feed-forward, every 10 ms.
  double worst_m = 0;
  for (std::int64_t t = 0; t < 4000; t += 10) {
    const double x = -0.2 + 0.1 * double(t) * 1e-3;
    p::SetTarget st = Target(x, 0.0);
    st.vx_um_s = 100000;
    host.Send(st);
    host.RunTo(t + 10);
    const double expected_x = -0.2 + 0.1 * double(t + 10) * 1e-3;
    if (t > 1500) worst_m = std::max(worst_m, std::abs(host.device.stage().p_m.x - expected_x));
  }
  EXPECT_LT(worst_m, 1e-5);  // 10 µm: feed-forward leaves no steady lag
}

TEST(PropSimDevice, HeartbeatLossStopsTheStageWithinTheStatedTime) {
  const SimDeviceDef def = DefaultSim();
  Host host(def);
  host.Send(p::Hello{10});
  host.Send(p::Magnet{true});
  host.Stream(3000, Target(-0.55, 0.0));
  // Towards the far end at the stage's own top speed; it is still far from there at the trip.
  host.Stream(3600, Target(0.55, 0.0, def.speed_m_s, def.accel_m_s2));
  ASSERT_NEAR(glm::length(host.device.stage().v_m_s), def.speed_m_s, 1e-9);
  const std::int64_t last_frame_ms = 3590;
  ASSERT_TRUE(host.reply);
  const int watchdog = host.reply->watchdog_ms, stop = host.reply->stop_ms;

  host.RunTo(last_frame_ms + watchdog);
  EXPECT_TRUE(host.device.stage().magnet_on) << "not before the watchdog time";
  host.RunTo(last_frame_ms + watchdog + 1);
  EXPECT_FALSE(host.device.stage().magnet_on);
  EXPECT_TRUE(host.device.stage().faults & p::kFaultWatchdog);
  host.RunTo(last_frame_ms + watchdog + 1 + stop);
  EXPECT_EQ(glm::length(host.device.stage().v_m_s), 0.0);
  EXPECT_LT(host.device.stage().p_m.x, 0.0) << "it stopped by braking, not at its target";
  const glm::dvec2 rest = host.device.stage().p_m;
  host.RunTo(last_frame_ms + 3000);
  EXPECT_EQ(host.device.stage().p_m, rest);
  EXPECT_EQ(host.telemetry.back().state, p::DeviceState::kIdle);
  EXPECT_TRUE(host.telemetry.back().faults & p::kFaultWatchdog);

  // Commands are ignored until a new HELLO, which clears the latched fault.
  host.Send(Target(0.0, 0.0));
  host.RunTo(last_frame_ms + 3100);
  EXPECT_EQ(host.device.stage().p_m, rest);
  host.Send(p::Hello{10});
  host.Stream(last_frame_ms + 6000, Target(0.0, 0.0));
  EXPECT_LT(glm::length(host.device.stage().p_m), 1e-5);
  EXPECT_FALSE(host.telemetry.back().faults & p::kFaultWatchdog);
}

TEST(PropSimDevice, TargetsOutsideTheTravelAreClampedAndFlagged) {
  const SimDeviceDef def = DefaultSim();
  Host host(def);
  host.Send(p::Hello{10});
  host.Stream(6000, Target(3.0, -2.0));
  EXPECT_NEAR(host.device.stage().p_m.x, def.travel_max_m.x, 1e-9);
  EXPECT_NEAR(host.device.stage().p_m.y, def.travel_min_m.y, 1e-9);
  EXPECT_TRUE(host.telemetry.back().faults & p::kFaultTravel);
}

TEST(PropSimDevice, BadFramesAreCountedInTelemetry) {
  Host host(DefaultSim());
  host.Send(p::Hello{10});
  std::array<std::uint8_t, p::kMaxFrameBytes> buf;
  std::size_t n = p::EncodeFrame(p::Magnet{true}, ++host.seq, buf);
  buf[10] ^= 0x40;  // corrupt payload
  host.device.Receive(std::span(buf.data(), n));
  n = p::EncodeFrame(p::Magnet{true}, 1, buf);  // old sequence number
  host.device.Receive(std::span(buf.data(), n));
  host.RunTo(50);
  EXPECT_FALSE(host.device.stage().magnet_on);
  EXPECT_EQ(host.telemetry.back().rejected_frames, 2);
  EXPECT_EQ(host.device.received().count(p::Reject::kBadCrc), 1u);
  EXPECT_EQ(host.device.received().count(p::Reject::kOutOfOrder), 1u);
}

TEST(PropSimDevice, MagnetDragsTheCanWithFriction) {
  const SimDeviceDef def = DefaultSim();
  Host host(def);
  host.Send(p::Hello{10});
  host.Send(p::Magnet{true});
  // At a steady 0.1 m/s the can trails by friction / stiffness (1.9 mm, prop_drive.toml).
  double lag_sum = 0;
  int lag_n = 0;
  for (std::int64_t t = 0; t < 2000; t += 10) {
    p::SetTarget st = Target(0.1 * double(t) * 1e-3, 0.0);
    st.vx_um_s = 100000;
    host.Send(st);
    host.RunTo(t + 10);
    if (t > 1000) {
      lag_sum += host.device.magnet_xz_m().x - host.device.can().p_xz_m.x;
      ++lag_n;
    }
  }
  const double expected_lag =
      def.can_friction * (0.05 * 9.81 + def.magnet_pull_n) / def.magnet_stiffness_n_m;
  EXPECT_NEAR(lag_sum / lag_n, expected_lag, 0.2e-3);
  EXPECT_TRUE(host.device.can().on_magnet);

  // Magnet off: the can slides to a stop within a few mm and stays while the stage goes on.
  host.Send(p::Magnet{false});
  host.RunTo(2100);
  const glm::dvec2 dropped = host.device.can().p_xz_m;
  host.Stream(3000, Target(0.4, 0.0));
  EXPECT_EQ(host.device.can().p_xz_m, dropped);
  EXPECT_FALSE(host.device.can().on_magnet);
}

TEST(PropSimDevice, AHeldCanStaysWhileTheMagnetMovesOn) {
  const SimDeviceDef def = DefaultSim();
  Host host(def);
  host.Send(p::Hello{10});
  host.Send(p::Magnet{true});
  const glm::dvec2 start = host.device.can().p_xz_m;
  host.device.HoldCan(true);
  host.Stream(1000, Target(0.1, 0.0));
  EXPECT_EQ(host.device.can().p_xz_m, start);
  // Let go while the magnet is 10 cm away (beyond its range): the can stays put.
  host.device.HoldCan(false);
  host.Stream(1500, Target(0.1, 0.0));
  EXPECT_EQ(host.device.can().p_xz_m, start);
  // The magnet comes back under it and takes it along again.
  host.Stream(3000, Target(0.0, 0.0));
  host.Stream(5000, Target(-0.1, 0.0));
  EXPECT_NEAR(host.device.can().p_xz_m.x, -0.1, 3e-3);
}

TEST(PropSimDevice, SameInputsGiveTheSameBytes) {
  auto run = [] {
    Host host(DefaultSim());
    host.Send(p::Hello{10});
    host.Send(p::Magnet{true});
    host.Stream(1500, Target(0.2, 0.1));
    host.Stream(2500, Target(-0.3, 0.05));
    std::vector<std::int32_t> trace;
    for (const p::Telemetry& t : host.telemetry) {
      trace.push_back(t.x_um);
      trace.push_back(t.vy_um_s);
    }
    trace.push_back(std::int32_t(host.device.can().p_xz_m.x * 1e9));
    return trace;
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
}  // namespace kobito::propdrive
