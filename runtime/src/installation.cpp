#include "kobito/runtime/installation.hpp"

namespace kobito::runtime {

Result<Installation> LoadInstallation(const std::filesystem::path& config) {
  auto def = LoadInstallationDef(config.empty() ? DefaultInstallationFile() : config);
  if (!def) return std::unexpected(def.error());
  auto sim = LoadSimData(def->data);
  if (!sim) return std::unexpected(sim.error());
  auto tracking = tracking::LoadTrackingDef(def->data.tracking, sim->world.can_size_m);
  if (!tracking) return std::unexpected(tracking.error());
  return Installation{std::move(*def), std::move(*sim), std::move(*tracking)};
}

Result<Logger> OpenLog(const InstallationDef& def) {
  auto log = Logger::Open(def.log);
  if (!log) return std::unexpected(log.error());
  log->Info("log: {} (config {})", def.log.file.string(), def.file.string());
  if (def.calibration_file)
    log->Warn(
        "calibration.file {}: site calibration files are not applied yet; the tracking "
        "config's camera model and layouts are used",
        def.calibration_file->string());
  return log;
}

}  // namespace kobito::runtime
