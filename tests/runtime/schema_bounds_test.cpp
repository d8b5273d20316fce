// Every numeric field of every default data file (config/default/**/*.toml, found by walking the
// files) is set, one at a time, to an absurd value: 1e308, -1e308 and -1 (integers: 2^63 - 1,
// -2^63 and -1). Each must be refused by the file's loader with a message naming the file and the
// field, unless the table below says why the field may take it (-1 only: a signed position,
// angle or offset). A new field without bounds, or a new file without its loader here, fails.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <regex>
#include <set>

#include "cli_fixture.hpp"
#include "kobito/animation/animator.hpp"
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
#include "kobito/runtime/demo_world.hpp"
#include "kobito/runtime/force_experiment.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_config.hpp"
#include "kobito/window/settings.hpp"
#include "toml.hpp"  // config/src: toml++ as the reader uses it

namespace kobito {
namespace {

namespace fs = std::filesystem;
using Loader = std::function<std::optional<Error>(const fs::path& dir)>;

template <class T>
std::optional<Error> ErrorOf(const Result<T>& r) {
  return r ? std::nullopt : std::optional<Error>(r.error());
}

// The loader that reads each file (by its path in the data folder); it reads the copy in `dir`.
const std::map<std::string, Loader>& Loaders() {
  static const std::map<std::string, Loader> loaders = [] {
    std::map<std::string, Loader> m;
    m["installation.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadInstallationDef(d / "installation.toml"));
    };
    m["world.toml"] = [](const fs::path& d) { return ErrorOf(LoadWorldDef(d / "world.toml")); };
    m["kobito.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadCharacterDef(d / "kobito.toml"));
    };
    m["scenarios.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadScenarioSet(d / "scenarios.toml"));
    };
    const Loader animation = [](const fs::path& d) {
      return ErrorOf(animation::LoadCharacterAnimation(d / "keyframes" / "kobito.toml"));
    };
    m["keyframes/kobito.toml"] = m["keyframes/kobito_space.toml"] = animation;
    // A set file alone against the default space and model: the whole animation is slow to load.
    const auto set_file = std::make_shared<const animation::KeyframeSetFile>(
        animation::LoadKeyframeSetFile(DefaultDataDir() / "keyframes" / "walk.toml").value());
    for (const char* f : {"push", "run", "stand_up_1", "stand_up_2", "walk"})
      m[fmt::format("keyframes/{}.toml", f)] = [set_file, f](const fs::path& d) {
        return ErrorOf(animation::LoadKeyframeSet(d / "keyframes" / fmt::format("{}.toml", f),
                                                  d / "keyframes" / "kobito_space.toml",
                                                  set_file->space, set_file->model.skeleton));
      };
    // What these loaders are given from other files: the default world's and Kobito's.
    const WorldDef world = LoadWorldDef(DefaultDataDir() / "world.toml").value();
    const double kobito_height_m = LoadCharacterDef(DefaultDataDir() / "kobito.toml")->height_m;
    const Loader tracking = [world](const fs::path& d) {
      return ErrorOf(
          tracking::LoadTrackingConfig(d / "tracking" / "tracking.toml", world.can_size_m));
    };
    for (const char* f : {"tracking", "camera", "can_tags", "table_tags"})
      m[fmt::format("tracking/{}.toml", f)] = tracking;
    m["tracking/synthetic.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadSyntheticSceneDef(d / "tracking" / "synthetic.toml"));
    };
    m["visitor.toml"] = [world, kobito_height_m](const fs::path& d) {
      const DemoGeometry geometry{
          {world.table_size_m.x, world.table_size_m.z}, world.can_size_m, kobito_height_m};
      return ErrorOf(LoadVisitorDef(d / "visitor.toml", geometry));
    };
    m["window.toml"] = [](const fs::path& d) {
      return ErrorOf(window::LoadWindowSettings(d / "window.toml"));
    };
    m["prop_drive.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadPropDriveDef(d / "prop_drive.toml"));
    };
    m["experiment.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadExperimentDef(d / "experiment.toml"));
    };
    m["site_calibration.toml"] = [](const fs::path& d) {
      return ErrorOf(calibration::LoadSiteCalibration(d / "site_calibration.toml", {}));
    };
    m["calibration/actuator_calibration.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadActuatorCalibrationDef(d / "calibration" / "actuator_calibration.toml"));
    };
    m["calibration/display_calibration.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadBlinkTestDef(d / "calibration" / "display_calibration.toml"));
    };
    m["calibration/board.toml"] = [](const fs::path& d) {
      return ErrorOf(calibration::LoadBoard(d / "calibration" / "board.toml"));
    };
    // The synthetic camera: the one camera_calibration.toml names.
    const Loader camera_calibration = [](const fs::path& d) -> std::optional<Error> {
      auto def = LoadCameraCalibrationDef(d / "calibration" / "camera_calibration.toml");
      if (!def) return def.error();
      return ErrorOf(tracking::LoadCameraModel(def->synthetic.camera_file));
    };
    m["calibration/camera_calibration.toml"] = camera_calibration;
    m["calibration/synthetic_camera.toml"] = camera_calibration;
    m["calibration/layout.toml"] = [](const fs::path& d) {
      return ErrorOf(LoadLayoutCalibrationDef(d / "calibration" / "layout.toml"));
    };
    return m;
  }();
  return loaders;
}

// Files no part of the program reads.
const std::map<std::string, std::string> kNotRead = {
    {"models/kobito_model.toml", "the source animation/tools/make_model.py makes kobito.gltf of"}};

// Fields that may be -1 (a regex over "file: path"; array indices of tables written [*]): signed
// quantities. Every field refuses 1e308 and -1e308.
const std::pair<const char*, const char*> kNegativeAllowed[] = {
    {"world.toml: limits.fallen_below_m", "a height below the table top"},
    {"kobito.toml: body.com_m\\[\\d\\]", "a point in the body frame"},
    {"kobito.toml: shape\\..*\\.points_m.*", "points in the body frame"},
    {"kobito.toml: control\\.actions\\..*\\.(v0|w0)", "backwards, turning right"},
    {"scenarios.toml: .*p_m\\[\\d\\]", "positions in the table frame"},
    {"scenarios.toml: .*(yaw|pitch|roll)_deg", "signed angles"},
    {"keyframes/kobito_space.toml: axis\\[\\*\\]\\.min", "an axis from a negative angle"},
    {"keyframes/.*: keyframe\\[\\*\\]\\.(at|root_m|joints_deg|joints)\\b.*",
     "coordinates, positions and joint angles"},
    {"tracking/(can|table)_tags.toml: tag\\[\\*\\]\\.[pq]\\[\\d\\]",
     "a tag's position and rotation"},
    {"tracking/camera.toml: distortion\\[\\*\\]", "distortion coefficients are signed"},
    {"tracking/synthetic.toml: (look\\.light_dir|camera\\.eye_m|camera\\.target_m|can\\.centre_m)"
     "\\[\\d\\]",
     "a direction and positions in the table frame"},
    {"visitor.toml: can\\.(start_m|area_min_m|area_max_m)\\[\\d\\]", "positions on the table"},
    {"window.toml: look\\.light_dir\\[\\d\\]", "a direction"},
    {"prop_drive.toml: sim\\.travel_(min|max)_m\\[\\d\\]", "the stage's travel about its centre"},
    {"experiment.toml: (grid\\.lateral|grid\\.directions_deg|double\\.second_directions_deg)"
     "\\[(\\*|\\d)\\]",
     "points left of the middle, signed directions"},
    {"experiment.toml: sheet\\.camera_(from_table|looks_at)_m\\[\\d\\]", "positions"},
    {"site_calibration.toml: (display\\.homography\\[\\*\\]|actuator\\.[pq]\\[\\d\\])",
     "a homography, the stage's position and rotation"},
    {"calibration/actuator_calibration.toml: stage\\.height_m", "the stage below the table top"},
    {"calibration/synthetic_camera.toml: distortion\\[\\*\\]", "signed coefficients"},
};

struct Leaf {
  std::string pattern;  // the path with the indices of tables in arrays as [*]
  std::string path;     // this occurrence's path
  std::string key;      // the last key on the path: the error names it
  toml::source_region at;
  bool integer;
};

void Walk(const toml::node& n, const std::string& path, const std::string& pattern,
          const std::string& key, std::vector<Leaf>& out) {
  if (const toml::table* t = n.as_table()) {
    for (auto&& [k, v] : *t) {
      const std::string name(k.str());
      Walk(v, path.empty() ? name : path + "." + name,
           pattern.empty() ? name : pattern + "." + name, name, out);
    }
  } else if (const toml::array* a = n.as_array()) {
    // A short list of numbers is a vector: each component apart; elements of longer lists and
    // of lists of tables or lists are alike, the first stands for all.
    const bool vector = a->size() <= 4 &&
                        std::ranges::all_of(*a, [](const toml::node& e) { return e.is_number(); });
    for (size_t i = 0; i < a->size(); ++i) {
      const std::string index = fmt::format("[{}]", i);
      Walk(*a->get(i), path + index, pattern + (vector ? index : "[*]"), key, out);
    }
  } else if (n.is_integer() || n.is_floating_point()) {
    out.push_back({pattern, path, key, n.source(), n.is_integer()});
  }
}

std::string Slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The text with the value at `at` (ASCII data: columns are bytes) replaced by `value`.
std::string Replaced(const std::string& text, const toml::source_region& at,
                     const std::string& value) {
  auto offset = [&](const toml::source_position& p) {
    size_t o = 0;
    for (toml::source_index line = 1; line < p.line; ++line) o = text.find('\n', o) + 1;
    return o + p.column - 1;
  };
  const size_t from = offset(at.begin), to = offset(at.end);
  return text.substr(0, from) + value + text.substr(to);
}

TEST(SchemaBounds, EveryNumericFieldOfEveryDataFileRefusesAbsurdValues) {
  const fs::path defaults = DefaultDataDir();
  const fs::path dir = test_support::CopyOfData("bounds");
  std::vector<std::string> failures;
  int probes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(defaults)) {
    if (entry.path().extension() != ".toml") continue;
    const std::string name = fs::relative(entry.path(), defaults).generic_string();
    if (kNotRead.contains(name)) continue;
    const auto loader = Loaders().find(name);
    if (loader == Loaders().end()) {
      failures.push_back(name + ": no loader in this test's table (or list it as not read)");
      continue;
    }
    const std::string text = Slurp(entry.path());
    auto parsed = toml::parse(text, name);
    ASSERT_TRUE(parsed) << name;
    std::vector<Leaf> leaves;
    Walk(parsed.table(), "", "", "", leaves);
    ASSERT_FALSE(loader->second(dir)) << name << ": the default data must load";
    std::set<std::string> seen;
    for (const Leaf& leaf : leaves) {
      if (!seen.insert(leaf.pattern).second) continue;
      const std::string field = name + ": " + leaf.pattern;
      bool negative_allowed = false;
      for (const auto& [re, why] : kNegativeAllowed)
        negative_allowed |= *re && std::regex_match(field, std::regex(re));
      const std::string huge = leaf.integer ? "9223372036854775807" : "1e308";
      const std::string minus_huge = leaf.integer ? "-9223372036854775808" : "-1e308";
      const std::string minus_one = leaf.integer ? "-1" : "-1.0";
      for (const std::string& value : {huge, minus_huge, minus_one}) {
        if (value == minus_one && negative_allowed) continue;
        ++probes;
        std::ofstream(dir / name, std::ios::binary) << Replaced(text, leaf.at, value);
        const std::optional<Error> error = loader->second(dir);
        if (!error)
          failures.push_back(fmt::format("{} = {}: accepted", field, value));
        else if (error->message().find(fs::path(name).filename().string()) == std::string::npos ||
                 error->message().find(leaf.key) == std::string::npos)
          failures.push_back(fmt::format("{} = {}: the message does not name file and field: {}",
                                         field, value, error->message()));
      }
      std::ofstream(dir / name, std::ios::binary) << text;
    }
  }
  std::string all;
  for (const std::string& f : failures) all += f + "\n";
  EXPECT_TRUE(failures.empty()) << failures.size() << " of " << probes << " probes:\n" << all;
  EXPECT_GT(probes, 1000);
}

}  // namespace
}  // namespace kobito
