// libFuzzer target for the typed loaders of the TOML files a user hands the program (the
// schemas: fields, types, ranges, cross-checks and the files a file names), where reader_fuzz
// covers only the TOML reader. The input is written once and read as each kind of file from the
// folder that kind lives in, in a copy of config/default made of links, so the files an input
// names (camera = "camera.toml", world = "world.toml") are the real ones. Any bytes must give a
// definition or an error naming a file.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>

#include "fuzz/scratch_file.hpp"
#include "kobito/animation/keyframe_set.hpp"
#include "kobito/calibration/board.hpp"
#include "kobito/calibration/site_calibration.hpp"
#include "kobito/config/actuator_calibration_def.hpp"
#include "kobito/config/camera_calibration_def.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/display_calibration_def.hpp"
#include "kobito/config/installation_def.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/layout_def.hpp"
#include "kobito/config/scenarios_def.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_config.hpp"
#include "kobito/window/settings.hpp"

namespace {

namespace fs = std::filesystem;

// The scratch folder as a copy of config/default: links to its files, one level of folders.
// The input goes to <scratch>/fuzz.toml, hard-linked into the folders below.
struct Scratch {
  fs::path root = kobito::fuzz::ScratchDir() / "data";
  fs::path top = root / "fuzz.toml";
  Scratch() {
    const fs::path data = kobito::DefaultDataDir();
    fs::create_directories(root);
    for (const fs::directory_entry& e : fs::directory_iterator(data)) {
      const fs::path to = root / e.path().filename();
      if (!e.is_directory()) {
        fs::create_symlink(e.path(), to);
        continue;
      }
      fs::create_directory(to);
      for (const fs::directory_entry& f : fs::directory_iterator(e.path()))
        fs::create_symlink(f.path(), to / f.path().filename());
    }
    kobito::fuzz::WriteInput(top, nullptr, 0);
    for (const char* dir : {"tracking", "calibration", "keyframes"})
      fs::create_hard_link(top, root / dir / "fuzz.toml");
  }
  fs::path In(const char* dir) const { return root / dir / "fuzz.toml"; }
};

template <class R>
void Check(const R& loaded) {
  if (!loaded && loaded.error().where.empty()) std::abort();  // every error names a file
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace kobito;
  static const Scratch scratch;
  static const WorldDef world = *LoadWorldDef(scratch.root / "world.toml");
  static const calibration::SiteExpectations expect = [] {
    calibration::SiteExpectations e;  // a fixed day, so a run repeats
    e.today = std::chrono::sys_days{std::chrono::year{2026} / 12 / 18};
    return e;
  }();
  fuzz::WriteInput(scratch.top, data, size);

  const fs::path& top = scratch.top;
  Check(LoadWorldDef(top));
  Check(LoadCharacterDef(top));
  Check(LoadScenarioSet(top));
  Check(LoadInstallationDef(top));
  Check(calibration::LoadSiteCalibration(top, expect));
  Check(LoadPropDriveDef(top));
  Check(window::LoadWindowSettings(top));

  const fs::path tracking = scratch.In("tracking");
  Check(tracking::LoadTrackingConfig(tracking, world.can_size_m));
  Check(tracking::LoadCameraModel(tracking));
  Check(tracking::LoadTagLayout(tracking));
  Check(LoadSyntheticSceneDef(tracking));

  const fs::path calib = scratch.In("calibration");
  Check(calibration::LoadBoard(calib));
  const auto camera_calibration = LoadCameraCalibrationDef(calib);
  Check(camera_calibration);
  if (camera_calibration)
    Check(tracking::LoadCameraModel(camera_calibration->synthetic.camera_file));
  Check(LoadLayoutCalibrationDef(calib));
  Check(LoadActuatorCalibrationDef(calib));
  Check(LoadPointPairs(calib));

  Check(animation::LoadKeyframeSpace(scratch.In("keyframes")));
  return 0;
}
