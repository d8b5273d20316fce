#include "kobito/config/prop_drive_def.hpp"

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {

std::filesystem::path DefaultPropDriveFile() { return DefaultDataDir() / "prop_drive.toml"; }

Result<PropDriveDef> LoadPropDriveDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultPropDriveFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  PropDriveDef c;
  PropDriveSettings& d = c.drive;

  TableReader device = root.Table("device");
  d.enabled = device.Bool("enabled");
  d.vid = std::uint16_t(device.Integer("vid", Between(0, 0xFFFF)));
  d.pid = std::uint16_t(device.Integer("pid", Between(0, 0xFFFF)));
  d.serial = device.String("serial");

  TableReader link = root.Table("link");
  d.command_period_ms = link.Integer("command_period_ms", Between(1, 100));
  d.heartbeat_ms = link.Integer("heartbeat_ms", Between(1, 500));
  d.telemetry_period_ms = link.Integer("telemetry_period_ms", Between(5, 1000));
  d.telemetry_timeout_ms = link.Integer("telemetry_timeout_ms", Between(10, 10000));
  d.transfer_timeout_ms = link.Integer("transfer_timeout_ms", Between(1, 1000));
  d.hello_timeout_ms = link.Integer("hello_timeout_ms", Between(10, 10000));
  d.hello_tries = link.Integer("hello_tries", Between(1, 100));
  d.reconnect_ms = link.Integer("reconnect_ms", Between(10, 60000));
  if (link.ok() && d.heartbeat_ms < d.command_period_ms)
    link.Error("heartbeat_ms", "must be at least command_period_ms");
  if (link.ok() && d.telemetry_timeout_ms <= 2 * d.telemetry_period_ms)
    link.Error("telemetry_timeout_ms", "must be more than twice telemetry_period_ms");

  TableReader safety = root.Table("safety");
  d.margin_m = safety.Number("margin_m", Between(0.0, 1.0));
  d.speed_m_s = safety.Number("speed_m_s", Between(1e-3, 5.0));
  d.accel_m_s2 = safety.Number("accel_m_s2", Between(1e-3, 50.0));
  d.servo_accel_m_s2 = safety.Number("servo_accel_m_s2", Between(1e-3, 100.0));
  if (safety.ok() && d.servo_accel_m_s2 < d.accel_m_s2)
    safety.Error("servo_accel_m_s2", "must be at least accel_m_s2");
  d.tracking_stale_s = safety.Number("tracking_stale_s", Between(0.0, 10.0));

  SimDeviceDef& s = c.sim;
  TableReader sim = root.Table("sim");
  s.travel_min_m = sim.Vec2("travel_min_m", Between(-10.0, 10.0));
  s.travel_max_m = sim.Vec2("travel_max_m", Between(-10.0, 10.0));
  if (sim.ok() && !(s.travel_max_m.x > s.travel_min_m.x && s.travel_max_m.y > s.travel_min_m.y))
    sim.Error("travel_max_m", "must be greater than travel_min_m on both axes");
  s.speed_m_s = sim.Number("speed_m_s", Between(1e-3, 5.0));
  s.accel_m_s2 = sim.Number("accel_m_s2", Between(1e-3, 100.0));
  s.lag_s = sim.Number("lag_s", Between(1e-3, 1.0));
  s.rest_m_s = sim.Number("rest_m_s", {.min = 0.0, .max = 0.1, .min_open = true});
  s.watchdog_ms = sim.Integer("watchdog_ms", Between(100, 1000));
  const std::vector<double> fw = sim.NumberList("firmware", Between(0, 65535));
  if (sim.ok() && (fw.size() != 3 || fw[0] > 255 || fw[1] > 255))
    sim.Error("firmware", "expected [major, minor, patch] with major and minor 0..255");
  if (sim.ok()) s.firmware = {int(fw[0]), int(fw[1]), int(fw[2])};
  TableReader can = sim.Table("can");
  s.can_friction = can.Number("friction", Between(0.0, 2.0));
  // A magnet that holds a can of some 50 g: forces of newtons, offsets of millimetres.
  s.magnet_pull_n = can.Number("magnet_pull_n", Between(0.0, 1000.0));
  s.magnet_stiffness_n_m =
      can.Number("magnet_stiffness_n_m", {.min = 0.0, .max = 1e6, .min_open = true});
  s.magnet_damping_n_s_m = can.Number("magnet_damping_n_s_m", Between(0.0, 1e4));
  s.magnet_max_force_n =
      can.Number("magnet_max_force_n", {.min = 0.0, .max = 1000.0, .min_open = true});
  s.magnet_range_m = can.Number("magnet_range_m", {.min = 0.0, .max = 1.0, .min_open = true});

  if (auto err = doc->Finish()) return std::unexpected(*err);
  return c;
}

}  // namespace kobito
