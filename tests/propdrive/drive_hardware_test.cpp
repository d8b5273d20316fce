// A real prop drive (label `hardware`, never in CI; README "Tests"): opens the device that
// prop_drive.toml selects ($KOBITO_PROP_DRIVE_CONFIG or the default one), says HELLO, reads
// telemetry, moves the stage 5 mm along table x with the magnet off, and stops it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <glm/geometric.hpp>
#include <mutex>
#include <thread>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/propdrive/libusb_transport.hpp"

namespace kobito::propdrive {
namespace {

bool WaitFor(const std::function<bool()>& done, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

TEST(PropDriveHardware, HelloTelemetryMoveFiveMillimetresAndStop) {
  const char* env = std::getenv("KOBITO_PROP_DRIVE_CONFIG");
  const std::filesystem::path file = env ? env : DefaultDataDir() / "prop_drive.toml";
  auto config = LoadPropDriveDef(file);
  ASSERT_TRUE(config) << config.error().message();
  auto world = LoadWorldDef(DefaultDataDir() / "world.toml");
  ASSERT_TRUE(world) << world.error().message();
  auto workspace = WorkspaceFromTable(world->table_size_m, config->drive.margin_m);
  ASSERT_TRUE(workspace) << workspace.error().message();
  auto transport = OpenLibusbTransport();
  ASSERT_TRUE(transport) << transport.error().message();

  std::mutex mu;
  std::string log;
  auto drive =
      PropDrive::Start(config->drive, *workspace, {}, std::move(*transport),
                       PropDrive::Threading::kOwnThread, [&](std::string_view line) {
                         std::lock_guard lock(mu);
                         log += std::string(line) + "\n";
                         fprintf(stderr, "prop drive: %.*s\n", int(line.size()), line.data());
                       });
  ASSERT_TRUE(drive) << drive.error().message();
  PropDrive& d = **drive;
  ASSERT_TRUE(WaitFor([&] { return d.Status().state == PropDriveState::kConnected; },
                      std::chrono::seconds(10)))
      << "no connection within 10 s:\n"
      << log;
  const PropTelemetry start = d.LatestTelemetry();
  ASSERT_TRUE(start.valid);
  std::fprintf(stderr, "firmware %d.%d.%d, stage at (%.4f, %.4f) m, faults 0x%04x\n",
               start.firmware.major, start.firmware.minor, start.firmware.patch,
               start.stage_p_xz_m.x, start.stage_p_xz_m.y, start.faults);

  const glm::dvec2 target = workspace->Clamp(start.stage_p_xz_m + glm::dvec2(0.005, 0.0));
  auto arrived = [&] {
    d.SetTarget({.p_xz_m = target, .magnet = false});
    return glm::length(d.LatestTelemetry().stage_p_xz_m - target) < 0.5e-3;
  };
  EXPECT_TRUE(WaitFor(arrived, std::chrono::seconds(5))) << "did not reach the target:\n" << log;
  EXPECT_EQ(d.Status().received.rejected_total(), 0u);
  EXPECT_EQ(d.Status().device_rejected, 0);
  drive->reset();  // STOP and magnet off, then close
}

}  // namespace
}  // namespace kobito::propdrive
