// The host driver against the simulated device over the same byte interface as libusb
// (docs/prop-drive.md): connect, stream targets, faults on the link, unplug and replug, a stalled
// transfer, heartbeat loss, and no device at all. Stepped tests run in simulated time; threaded
// ones wait with generous deadlines that only guard against hanging.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <glm/geometric.hpp>
#include <mutex>
#include <thread>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/libusb_transport.hpp"
#include "kobito/propdrive/sim_bus.hpp"

namespace kobito::propdrive {
namespace {

constexpr StampNs kMs = 1'000'000;

// Collects the driver's messages.
class LogCapture {
 public:
  PropLog Sink() {
    return [this](std::string_view line) {
      std::lock_guard lock(mu_);
      lines_.emplace_back(line);
    };
  }
  std::vector<std::string> lines() const {
    std::lock_guard lock(mu_);
    return lines_;
  }
  int Count(std::string_view part) const {
    std::lock_guard lock(mu_);
    return int(std::count_if(lines_.begin(), lines_.end(), [&](const std::string& l) {
      return l.find(part) != std::string::npos;
    }));
  }
  std::string All() const {
    std::string s;
    for (const std::string& l : lines()) s += l + "\n";
    return s;
  }

 private:
  mutable std::mutex mu_;
  std::vector<std::string> lines_;
};

struct DriveSetup {
  PropDriveDef config;
  Workspace workspace;
  double can_mass_kg = 0.05;
};

DriveSetup DefaultSetup() {
  DriveSetup s;
  auto config = LoadPropDriveDef(DefaultDataDir() / "prop_drive.toml");
  auto world = LoadWorldDef(DefaultDataDir() / "world.toml");
  EXPECT_TRUE(config && world);
  s.config = *config;
  s.workspace = *WorkspaceFromTable(world->table_size_m, config->drive.margin_m);
  s.can_mass_kg = world->can_mass_kg;
  return s;
}

// The stage is mounted turned and offset; the driver knows it from a (perfect) calibration.
const StageTransform kMount = StageTransform::Similarity(0.2, 1.0, {0.01, -0.005});

// Driver and device in simulated time: every Step advances both by `step`.
class SteppedRig {
 public:
  explicit SteppedRig(bool hotplug = true, bool plugged = true) : setup_(DefaultSetup()) {
    SimDeviceDef def = setup_.config.sim;
    def.T_table_stage = kMount;
    SimBusOptions options;
    options.hotplug = hotplug;
    options.clock = [this] { return now; };
    bus = std::make_unique<SimPropBus>(def, setup_.can_mass_kg, options);
    bus->Plug(plugged);
    auto started = PropDrive::Start(setup_.config.drive, setup_.workspace, kMount, bus->Transport(),
                                    PropDrive::Threading::kCallerSteps, log.Sink());
    EXPECT_TRUE(started) << started.error().message();
    drive = std::move(*started);
  }

  // Runs for `seconds`, calling `each` before every step (a frame loop setting targets).
  void Run(double seconds, const std::function<void()>& each = {}) {
    const StampNs end = now + StampNs(seconds * 1e9);
    while (now < end) {
      now += 2 * kMs;
      if (each) each();
      drive->Step(now);
    }
  }
  // A frame loop that asks for `target` with fresh tracking.
  void Follow(double seconds, glm::dvec2 target, bool magnet = true) {
    Run(seconds, [&] { drive->SetTarget({.p_xz_m = target, .magnet = magnet}); });
  }
  glm::dvec2 StageOnTable() const { return kMount.ToTable(bus->stage().p_m); }
  const DriveSetup& setup() const { return setup_; }

  StampNs now = 1'000 * kMs;
  LogCapture log;
  std::unique_ptr<SimPropBus> bus;
  std::unique_ptr<PropDrive> drive;

 private:
  DriveSetup setup_;
};

TEST(PropDrive, ConnectsAndMovesTheCanToATarget) {
  SteppedRig rig;
  rig.Run(0.1);
  ASSERT_EQ(rig.drive->Status().state, PropDriveState::kConnected) << rig.log.All();
  EXPECT_EQ(rig.log.Count("connected to 1209:0001 serial SIM-0001 at sim 1: firmware 0.1.0"), 1)
      << rig.log.All();
  const glm::dvec2 target{0.2, -0.1};
  rig.Follow(4.0, target);
  const PropTelemetry t = rig.drive->LatestTelemetry();
  ASSERT_TRUE(t.valid);
  // Telemetry comes back in the table frame through the same transform.
  EXPECT_LT(glm::length(t.stage_p_xz_m - target), 1e-5);
  EXPECT_LT(glm::length(rig.StageOnTable() - target), 1e-5);
  EXPECT_TRUE(t.magnet_on);
  EXPECT_LT(glm::length(rig.bus->can().p_xz_m - target), 3e-3);  // dragged along, within 3 mm
  const PropDriveStatus s = rig.drive->Status();
  EXPECT_FALSE(s.visual_only());
  EXPECT_EQ(s.connects, 1u);
  EXPECT_EQ(s.received.rejected_total(), 0u);
  EXPECT_EQ(s.device_rejected, 0);
  EXPECT_GT(s.frames_sent, 100u);
}

TEST(PropDrive, NeverCommandsBeyondTheWorkspace) {
  SteppedRig rig;
  double worst_outside_m = 0;
  rig.Run(6.0, [&] {
    rig.drive->SetTarget({.p_xz_m = {3.0, 1e9}});
    const glm::dvec2 p = rig.StageOnTable();
    const Workspace& w = rig.setup().workspace;
    worst_outside_m = std::max({worst_outside_m, p.x - w.max_xz_m.x, p.y - w.max_xz_m.y});
  });
  // In the corner, short of the edges by the limiter's 1.3 mm sliver.
  EXPECT_LT(glm::length(rig.StageOnTable() - rig.setup().workspace.max_xz_m), 2e-3);
  EXPECT_LE(worst_outside_m, 0.0);
  EXPECT_GT(rig.drive->Status().clamped_ticks, 0u);
}

TEST(PropDrive, StaleTrackingStopsTheStageAndReleasesTheCan) {
  SteppedRig rig;
  rig.Follow(1.0, {-0.3, 0.0});
  ASSERT_TRUE(rig.bus->stage().magnet_on);
  // The frame loop stops calling: its last target ages until it is stale.
  const double stale_s = rig.setup().config.drive.tracking_stale_s;
  const double brake_s = rig.setup().config.drive.speed_m_s / rig.setup().config.drive.accel_m_s2;
  rig.Run(stale_s + brake_s + 0.2);
  EXPECT_FALSE(rig.bus->stage().magnet_on);
  EXPECT_LT(glm::length(rig.bus->stage().v_m_s), 1e-4);
  EXPECT_GT(rig.drive->Status().stale_ticks, 0u);
  EXPECT_TRUE(rig.drive->LatestTelemetry().command_flags & kLimitStale);
}

TEST(PropDrive, HeartbeatLossStopsTheStageWithinTheStatedTimeAndTheDriverRecovers) {
  SteppedRig rig;
  rig.Follow(1.5, {0.5, 0.0});
  ASSERT_GT(glm::length(rig.bus->stage().v_m_s), 0.2);
  // The host falls silent (its process hangs); the device keeps running.
  const StampNs silent_from = rig.now;
  const StampNs limit = silent_from + (200 + 1 + rig.bus->stop_ms()) * kMs;
  for (StampNs t = silent_from; t <= limit; t += kMs) rig.bus->AdvanceTo(t);
  EXPECT_EQ(glm::length(rig.bus->stage().v_m_s), 0.0);
  EXPECT_FALSE(rig.bus->stage().magnet_on);
  EXPECT_TRUE(rig.bus->stage().faults & wire::kFaultWatchdog);
  // When it comes back, the driver sees the ended session and starts a new one.
  rig.now = limit;
  rig.Follow(2.0, {0.5, 0.0});
  EXPECT_EQ(rig.drive->Status().state, PropDriveState::kConnected);
  EXPECT_EQ(rig.log.Count("watchdog saw no host frame for 200 ms"), 1) << rig.log.All();
  EXPECT_LT(glm::length(rig.StageOnTable() - glm::dvec2(0.5, 0.0)), 1e-5);
}

TEST(PropDrive, SurvivesALossyCorruptingSlowLink) {
  SteppedRig rig;
  rig.bus->SetFaults({.drop_rate = 0.002, .corrupt_rate = 0.002, .delay_ms = 20});
  rig.Follow(6.0, {-0.25, 0.2});
  const PropDriveStatus s = rig.drive->Status();
  EXPECT_EQ(s.state, PropDriveState::kConnected) << rig.log.All();
  EXPECT_LT(glm::length(rig.StageOnTable() - glm::dvec2(-0.25, 0.2)), 1e-5);
  EXPECT_GT(s.received.rejected_total(), 0u);  // bad frames were seen and refused
  EXPECT_GT(s.device_rejected, 0);
}

TEST(PropDrive, ReconnectsAfterUnplugWithHotplugAndByPolling) {
  for (bool hotplug : {true, false}) {
    SteppedRig rig(hotplug);
    rig.Follow(0.5, {0.1, 0.1});
    ASSERT_EQ(rig.drive->Status().state, PropDriveState::kConnected);
    rig.bus->Plug(false);
    rig.Follow(1.0, {0.1, 0.1});
    EXPECT_EQ(rig.drive->Status().state, PropDriveState::kNoDevice) << hotplug;
    EXPECT_TRUE(rig.drive->Status().visual_only());
    EXPECT_EQ(rig.log.Count("lost 1209:0001 serial SIM-0001 at sim 1"), 1) << rig.log.All();
    rig.bus->Plug(true);
    rig.Follow(2.0, {-0.1, 0.0});
    const PropDriveStatus s = rig.drive->Status();
    EXPECT_EQ(s.state, PropDriveState::kConnected) << hotplug << "\n" << rig.log.All();
    EXPECT_EQ(s.connects, 2u);
    EXPECT_EQ(s.disconnects, 1u);
    EXPECT_LT(glm::length(rig.StageOnTable() - glm::dvec2(-0.1, 0.0)), 1e-5);
  }
}

TEST(PropDrive, WithoutADeviceRunsVisualOnlyAndSaysSoOnce) {
  SteppedRig rig(true, false);
  rig.Follow(10.0, {0.1, 0.0});  // 20 reconnect intervals
  const PropDriveStatus s = rig.drive->Status();
  EXPECT_EQ(s.state, PropDriveState::kNoDevice);
  EXPECT_TRUE(s.visual_only());
  EXPECT_FALSE(rig.drive->LatestTelemetry().valid);
  ASSERT_EQ(rig.log.lines().size(), 1u) << rig.log.All();
  EXPECT_EQ(rig.log.lines()[0],
            "no USB device 1209:0001 found; running visual-only until one is plugged in");
}

TEST(PropDrive, WithoutADeviceOnRealUsbRunsVisualOnly) {
  DriveSetup setup = DefaultSetup();
  auto transport = OpenLibusbTransport();
  ASSERT_TRUE(transport) << transport.error().message();
  PropDriveSettings settings = setup.config.drive;
  settings.vid = 0x1209;
  settings.pid = 0xFFFE;  // no such device
  LogCapture log;
  auto drive = PropDrive::Start(settings, setup.workspace, {}, std::move(*transport),
                                PropDrive::Threading::kCallerSteps, log.Sink());
  ASSERT_TRUE(drive);
  for (StampNs t = 0; t < 5'000 * kMs; t += 100 * kMs) (*drive)->Step(t);
  EXPECT_TRUE((*drive)->Status().visual_only());
  ASSERT_EQ(log.lines().size(), 1u) << log.All();
  EXPECT_EQ(log.lines()[0],
            "no USB device 1209:fffe found; running visual-only until one is plugged in");
}

TEST(PropDrive, DisabledRunsVisualOnlyAndSaysSo) {
  DriveSetup setup = DefaultSetup();
  setup.config.drive.enabled = false;
  LogCapture log;
  auto drive = PropDrive::Start(setup.config.drive, setup.workspace, {}, nullptr,
                                PropDrive::Threading::kOwnThread, log.Sink());
  ASSERT_TRUE(drive);
  (*drive)->SetTarget({});
  EXPECT_EQ((*drive)->Status().state, PropDriveState::kDisabled);
  EXPECT_TRUE((*drive)->Status().visual_only());
  EXPECT_EQ(log.Count("disabled in prop_drive.toml"), 1);
}

TEST(PropDrive, RejectsASingularCalibration) {
  DriveSetup setup = DefaultSetup();
  StageTransform flat;
  flat.A = glm::dmat2(0.0);
  LogCapture log;
  auto drive = PropDrive::Start(setup.config.drive, setup.workspace, flat, nullptr,
                                PropDrive::Threading::kCallerSteps, log.Sink());
  ASSERT_FALSE(drive);
  EXPECT_NE(drive.error().message().find("stage transform"), std::string::npos);
}

// Threaded: the driver on its own thread with the steady clock, as in the installation.
class ThreadedRig {
 public:
  ThreadedRig() : setup_(DefaultSetup()) {
    bus = std::make_unique<SimPropBus>(setup_.config.sim, setup_.can_mass_kg, SimBusOptions{});
    auto started = PropDrive::Start(setup_.config.drive, setup_.workspace, {}, bus->Transport(),
                                    PropDrive::Threading::kOwnThread, log.Sink());
    EXPECT_TRUE(started) << started.error().message();
    drive = std::move(*started);
  }
  // Plays the frame loop (SetTarget every 5 ms) until `done` or the deadline (a hang guard).
  bool FollowUntil(glm::dvec2 target, const std::function<bool()>& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      drive->SetTarget({.p_xz_m = target});
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  bool Near(glm::dvec2 target) const {
    return glm::length(bus->stage().p_m - target) < 1e-4 &&
           bus->stage().state == wire::DeviceState::kReady;
  }

  LogCapture log;
  std::unique_ptr<SimPropBus> bus;
  std::unique_ptr<PropDrive> drive;

 private:
  DriveSetup setup_;
};

TEST(PropDriveThreaded, UnplugInTheMiddleAndReconnectWhenItReturns) {
  ThreadedRig rig;
  const glm::dvec2 a{0.3, 0.1}, b{-0.2, -0.1};
  ASSERT_TRUE(rig.FollowUntil(a, [&] { return rig.Near(a); })) << rig.log.All();
  // Unplug while it heads for b: the frame loop keeps calling and nothing breaks.
  rig.drive->SetTarget({.p_xz_m = b});
  ASSERT_TRUE(
      rig.FollowUntil(b, [&] { return rig.bus->stage().state == wire::DeviceState::kMoving; }));
  rig.bus->Plug(false);
  ASSERT_TRUE(
      rig.FollowUntil(b, [&] { return rig.drive->Status().state == PropDriveState::kNoDevice; }));
  EXPECT_FALSE(rig.drive->LatestTelemetry().valid);
  rig.bus->Plug(true);
  ASSERT_TRUE(rig.FollowUntil(b, [&] { return rig.Near(b); })) << rig.log.All();
  const PropDriveStatus s = rig.drive->Status();
  EXPECT_EQ(s.connects, 2u);
  EXPECT_EQ(s.state, PropDriveState::kConnected);
}

TEST(PropDriveThreaded, CallerNeverWaitsForAStalledTransfer) {
  ThreadedRig rig;
  ASSERT_TRUE(rig.FollowUntil({0.1, 0.0}, [&] { return rig.Near({0.1, 0.0}); })) << rig.log.All();
  rig.bus->Stall(true);
  rig.bus->WaitUntilStalled();  // the driver's thread is now inside a transfer that will not end
  // The frame loop's calls all return while that transfer is still blocked.
  for (int i = 0; i < 10000; ++i) {
    rig.drive->SetTarget({.p_xz_m = {0.2, 0.0}});
    (void)rig.drive->LatestTelemetry();
    (void)rig.drive->Status();
  }
  EXPECT_GT(rig.bus->blocked_transfers(), 0);
  rig.bus->Stall(false);
  // The device's watchdog ended the session meanwhile; the driver starts a new one and moves on.
  ASSERT_TRUE(rig.FollowUntil({0.2, 0.0}, [&] { return rig.Near({0.2, 0.0}); })) << rig.log.All();
}

TEST(PropDriveThreaded, ShuttingDownStopsTheStageAndReleasesTheCan) {
  ThreadedRig rig;
  ASSERT_TRUE(rig.FollowUntil({-0.4, 0.0}, [&] {
    return rig.bus->stage().magnet_on && rig.bus->stage().state == wire::DeviceState::kMoving;
  }));
  rig.drive.reset();
  // One device tick later: braking on STOP, long before its watchdog would have tripped.
  rig.bus->AdvanceTo(std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::steady_clock::now().time_since_epoch())
                         .count() +
                     2 * kMs);
  const SimStage s = rig.bus->stage();
  EXPECT_FALSE(s.magnet_on);
  EXPECT_EQ(s.state, wire::DeviceState::kStopping);
  EXPECT_FALSE(s.faults & wire::kFaultWatchdog);
}

}  // namespace
}  // namespace kobito::propdrive
