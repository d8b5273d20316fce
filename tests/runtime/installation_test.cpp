// The installation config: the embedded default loads and names every data file; a bad field is
// an error with file:line: field; paths resolve against the file's folder. Its site calibration
// file gives the tracking its camera model and layouts, is checked against the installation's
// camera, and its warnings reach the log.
#include "kobito/runtime/installation.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "../tracking/fake_v4l2.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/installation_def.hpp"
#include "temp_dir.hpp"

namespace kobito {
namespace {

using test_support::FreshDir;

std::string DefaultText() {
  std::ifstream in(DefaultInstallationFile());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::filesystem::path WriteEdited(const std::string& from, const std::string& to) {
  const auto file = FreshDir("config") / "installation.toml";
  const std::string text = DefaultText();
  EXPECT_NE(text.find(from), std::string::npos) << from;
  std::ofstream(file) << std::regex_replace(text, std::regex(from), to);
  return file;
}

TEST(Installation, DefaultLoadsWithEveryDataFileAndTheCamera) {
  auto def = LoadInstallationDef(DefaultInstallationFile());
  ASSERT_TRUE(def) << def.error().message();
  for (const auto* file :
       {&def->data.world, &def->data.kobito, &def->data.animation, &def->data.scenarios,
        &def->data.tracking, &def->data.synthetic, &def->data.window})
    EXPECT_TRUE(std::filesystem::is_regular_file(*file)) << file->string();
  EXPECT_EQ(def->camera.device, "/dev/video0");
  EXPECT_EQ(def->camera.size_px, glm::ivec2(1280, 720));
  EXPECT_EQ(def->log.file.filename(), "kobito.log");
  EXPECT_EQ(def->log.max_file_bytes, 10'000'000);
  EXPECT_EQ(def->log.keep_files, 5);
  EXPECT_EQ(def->log.level, LogLevel::kInfo);
  EXPECT_FALSE(def->calibration_file);

  auto inst = runtime::LoadInstallation({});  // the embedded default, as the commands load it
  ASSERT_TRUE(inst) << inst.error().message();
  EXPECT_EQ(inst->tracking.camera.width_px, def->camera.size_px.x);
  EXPECT_EQ(inst->sim.scenarios.Find("demo").has_value(), true);
}

TEST(Installation, BadFieldNamesFileLineAndField) {
  auto def = LoadInstallationDef(WriteEdited("keep_files = 5", "keep_files = -3"));
  ASSERT_FALSE(def);
  EXPECT_TRUE(
      std::regex_search(def.error().message(),
                        std::regex(R"(installation\.toml:\d+: log\.keep_files: must be >= 0)")))
      << def.error().message();
}

TEST(Installation, UnknownFieldIsAnError) {
  auto def = LoadInstallationDef(WriteEdited("fps = 30.0", "fps = 30.0\nexposure = 3"));
  ASSERT_FALSE(def);
  EXPECT_NE(def.error().message().find("camera.exposure"), std::string::npos)
      << def.error().message();
}

TEST(Installation, MissingFileIsNamed) {
  auto def = LoadInstallationDef("/nonexistent/installation.toml");
  ASSERT_FALSE(def);
  EXPECT_NE(def.error().message().find("/nonexistent/installation.toml"), std::string::npos)
      << def.error().message();
}

TEST(Installation, PathsResolveAgainstTheFileAndHome) {
  const auto file = WriteEdited("folder = \"~/.local/state/kobito\"", "folder = \"logs\"");
  auto def = LoadInstallationDef(file);
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->log.file, file.parent_path() / "logs" / "kobito.log");
  EXPECT_EQ(def->data.world, file.parent_path() / "." / "world.toml");

  auto home = LoadInstallationDef(DefaultInstallationFile());
  ASSERT_TRUE(home);
  EXPECT_EQ(home->log.file,
            std::filesystem::path(std::getenv("HOME")) / ".local/state/kobito/kobito.log");
}

TEST(Installation, CalibrationFileIsOptionalAndResolved) {
  auto def = LoadInstallationDef(
      WriteEdited("# file = \"site_calibration.toml\"", "file = \"site_calibration.toml\""));
  ASSERT_TRUE(def) << def.error().message();
  ASSERT_TRUE(def->calibration_file);
  EXPECT_EQ(def->calibration_file->filename(), "site_calibration.toml");
  EXPECT_TRUE(def->calibration_file->is_absolute());
}

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

using Edits = std::initializer_list<std::pair<std::string, std::string>>;

// Writes `from`'s text to `to` with each edit's first occurrence replaced.
void CopyEdited(const std::filesystem::path& from, const std::filesystem::path& to, Edits edits) {
  std::string text = ReadText(from);
  for (const auto& [old_text, new_text] : edits) {
    const size_t at = text.find(old_text);
    EXPECT_NE(at, std::string::npos) << old_text;
    if (at != std::string::npos) text.replace(at, old_text.size(), new_text);
  }
  std::ofstream(to) << text;
}

// A per-test installation on the default data whose [calibration] file is a copy of the default
// site file in its folder (with its own copies of the intrinsics and layouts), each edited; the
// log goes to the folder's logs/.
class SiteInstallation {
 public:
  explicit SiteInstallation(Edits site = {}, Edits installation = {}, Edits camera = {},
                            Edits table_tags = {})
      : dir_(test_support::FreshDir("site")) {
    const std::filesystem::path data = DefaultDataDir();
    std::filesystem::create_directories(dir_ / "tracking");
    CopyEdited(data / "site_calibration.toml", dir_ / "site_calibration.toml", site);
    CopyEdited(data / "tracking" / "camera.toml", dir_ / "tracking" / "camera.toml", camera);
    CopyEdited(data / "tracking" / "table_tags.toml", dir_ / "tracking" / "table_tags.toml",
               table_tags);
    CopyEdited(data / "tracking" / "can_tags.toml", dir_ / "tracking" / "can_tags.toml", {});
    CopyEdited(DefaultInstallationFile(), config(),
               {{"folder = \".\"", "folder = \"" + data.string() + "\""},
                {"folder = \"~/.local/state/kobito\"", "folder = \"logs\""},
                {"# file = \"site_calibration.toml\"", "file = \"site_calibration.toml\""}});
    if (installation.size()) CopyEdited(config(), config(), installation);
  }
  std::filesystem::path config() const { return dir_ / "installation.toml"; }
  std::filesystem::path site() const { return dir_ / "site_calibration.toml"; }
  std::filesystem::path log() const { return dir_ / "logs" / "kobito.log"; }

 private:
  std::filesystem::path dir_;
};

TEST(InstallationSite, TheSiteFileGivesTheTrackingItsCameraModelAndLayouts) {
  SiteInstallation files({}, {}, {{"fx_px = 910.0", "fx_px = 1002.5"}},
                         {{"p = [-0.5, 0.0, -0.32]", "p = [-0.4875, 0.0, -0.3185]"}});
  auto inst = runtime::LoadInstallation(files.config());
  ASSERT_TRUE(inst) << inst.error().message();
  ASSERT_TRUE(inst->site);
  EXPECT_EQ(inst->site->file, files.site());
  EXPECT_EQ(inst->tracking.camera.fx_px, 1002.5);
  EXPECT_EQ(inst->tracking.camera.fy_px, 910.0);
  EXPECT_EQ(inst->tracking.camera.cx_px, 641.3);
  EXPECT_EQ(inst->tracking.camera.width_px, 1280);
  const TagPlacement* tag = inst->tracking.table.Find(10);
  ASSERT_NE(tag, nullptr);
  EXPECT_EQ(tag->T_object_tag.p, glm::dvec3(-0.4875, 0.0, -0.3185));
  EXPECT_EQ(inst->tracking.can.tags.size(), inst->site->can.tags.size());
  // What the other parts read from it.
  EXPECT_EQ(inst->site->display.mapping.fill, DisplayMapping::Fill::kFit);
  EXPECT_FALSE(inst->site->actuator);

  // Without a site file, the tracking config's own camera model.
  auto plain = runtime::LoadInstallation({});
  ASSERT_TRUE(plain) << plain.error().message();
  EXPECT_FALSE(plain->site);
  EXPECT_EQ(plain->tracking.camera.fx_px, 910.0);
}

// The site's [display] is how the Kobito Window shows the image at this site: it overrides
// window.toml's monitor and fullscreen, and its blink-test latency is the run's display latency.
TEST(InstallationSite, TheSitesDisplayCalibrationSetsTheWindowAndTheDisplayLatency) {
  SiteInstallation files({{"monitor = 0", "monitor = 1"},
                          {"fullscreen = false", "fullscreen = true"},
                          {"rotation_deg = 0", "rotation_deg = 90"},
                          {"mirror = \"none\"", "mirror = \"horizontal\""},
                          {"mapping = \"fit\"", "mapping = \"crop\""},
                          {"# latency_ms = 80.0", "latency_ms = 83.5"}});
  auto inst = runtime::LoadInstallation(files.config());
  ASSERT_TRUE(inst) << inst.error().message();
  EXPECT_EQ(inst->window.monitor, 1);
  EXPECT_TRUE(inst->window.fullscreen);
  EXPECT_EQ(inst->window.display.rotation_deg, 90);
  EXPECT_EQ(inst->window.display.mirror, DisplayMapping::Mirror::kHorizontal);
  EXPECT_EQ(inst->window.display.fill, DisplayMapping::Fill::kCrop);
  EXPECT_EQ(runtime::DisplayLatencyMs(*inst), 83.5);

  auto plain = runtime::LoadInstallation({});
  ASSERT_TRUE(plain) << plain.error().message();
  EXPECT_FALSE(plain->window.fullscreen);
  EXPECT_EQ(plain->window.display.fill, DisplayMapping::Fill::kFit);
  EXPECT_FALSE(runtime::DisplayLatencyMs(*plain));
}

TEST(InstallationSite, ASiteCalibratedAtAnotherSizeThanTheCameraNamesFileAndField) {
  SiteInstallation files({}, {{"size_px = [1280, 720]", "size_px = [1920, 1080]"}});
  auto inst = runtime::LoadInstallation(files.config());
  ASSERT_FALSE(inst);
  EXPECT_TRUE(std::regex_search(
      inst.error().message(),
      std::regex(files.site().string() +
                 R"(:\d+: camera\.image_size_px: calibrated at 1280x720 but the camera in use )"
                 R"(delivers 1920x1080)")))
      << inst.error().message();
}

TEST(InstallationSite, AMissingSiteFileIsNamedWithTheConfigLineNamingIt) {
  SiteInstallation files({},
                         {{"file = \"site_calibration.toml\"", "file = \"sites/hall_b.toml\""}});
  auto inst = runtime::LoadInstallation(files.config());
  ASSERT_FALSE(inst);
  EXPECT_TRUE(std::regex_search(
      inst.error().message(),
      std::regex(
          R"(installation\.toml:\d+: calibration\.file: .*/sites/hall_b\.toml: no such file)")))
      << inst.error().message();
}

TEST(InstallationSite, AStaleSiteIsOneWarningInTheLog) {
  SiteInstallation files({{"max_age_days = 0", "max_age_days = 30"}});
  auto inst = runtime::LoadInstallation(files.config());
  ASSERT_TRUE(inst) << inst.error().message();
  {
    auto log = runtime::OpenLog(*inst);
    ASSERT_TRUE(log) << log.error().message();
  }
  const std::string text = ReadText(files.log());
  const std::regex stale(
      R"(warn.*site_calibration\.toml:\d+: date: stale: calibrated \d+ days ago \(max_age_days = 30\))");
  EXPECT_EQ(
      std::distance(std::sregex_iterator(text.begin(), text.end(), stale), std::sregex_iterator()),
      1)
      << text;
  EXPECT_EQ(text.find("not applied"), std::string::npos) << text;
}

TEST(InstallationSite, AnotherLiveCameraThanTheSitesIsRefusedNamingBoth) {
  SiteInstallation files({{"serial = \"\"", "serial = \"A1B2C3D4\""}});
  auto inst = runtime::LoadInstallation(files.config());
  ASSERT_TRUE(inst) << inst.error().message();
  test_support::FakeCamera camera;
  camera.card = "HD Pro Webcam C920";
  test_support::FakeDevice device(camera);
  auto live = tracking::QueryV4l2Identity("/dev/video-fake", device);
  ASSERT_TRUE(live) << live.error().message();
  auto same = runtime::CheckLiveCamera(*inst, *live);
  ASSERT_FALSE(same);
  EXPECT_TRUE(std::regex_search(
      same.error().message(),
      std::regex(files.site().string() +
                 R"(:\d+: camera\.card: calibrated with camera 'synthetic' \(serial A1B2C3D4\) )"
                 R"(but the camera in use is 'HD Pro Webcam C920': )")))
      << same.error().message();

  // The card of the file, another serial: another camera of the same model.
  camera.card = "synthetic";
  camera.serial = "99887766";
  live = tracking::QueryV4l2Identity("/dev/video-fake", device);
  ASSERT_TRUE(live);
  EXPECT_FALSE(runtime::CheckLiveCamera(*inst, *live));
  // The calibrated camera itself, and a camera that reports no serial.
  for (const char* serial : {"A1B2C3D4", ""}) {
    camera.serial = serial;
    live = tracking::QueryV4l2Identity("/dev/video-fake", device);
    ASSERT_TRUE(live);
    EXPECT_TRUE(runtime::CheckLiveCamera(*inst, *live)) << serial;
  }
}

TEST(InstallationSite, ASiteWithoutACameraIdentityAcceptsAnyCameraWithAWarning) {
  SiteInstallation files({{"card = \"synthetic\"", "card = \"\""}});
  auto inst = runtime::LoadInstallation(files.config());
  ASSERT_TRUE(inst) << inst.error().message();
  EXPECT_TRUE(runtime::CheckLiveCamera(*inst, {.card = "HD Pro Webcam C920", .serial = ""}));
  {
    auto log = runtime::OpenLog(*inst);
    ASSERT_TRUE(log) << log.error().message();
  }
  EXPECT_NE(ReadText(files.log()).find("camera.card: no camera identity recorded"),
            std::string::npos)
      << ReadText(files.log());
}

}  // namespace
}  // namespace kobito
