// Loading the tracking data: the defaults load clean; mistakes name file, line and field.
#include "kobito/tracking/tracking_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <tuple>
#include <utility>

#include "kobito/config/data_dir.hpp"

namespace kobito::tracking {
namespace {

// A copy of config/default/tracking with `file` replaced by `text`.
std::filesystem::path CopyWith(const std::string& file, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kobito_tracking_def_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::copy(DefaultDataDir() / "tracking", dir);
  std::ofstream(dir / file, std::ios::trunc) << text;
  return dir;
}

TEST(TrackingConfig, DefaultsLoad) {
  auto def = LoadTrackingConfig(DefaultDataDir() / "tracking/tracking.toml", 0.08);
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->camera.width_px, 1280);
  EXPECT_EQ(def->table.tags.size(), 8u);
  EXPECT_EQ(def->can.tags.size(), 5u);
  EXPECT_EQ(def->detector.family, "tag36h11");
}

TEST(TrackingConfig, DuplicateTagIdNamesFileLineAndField) {
  const auto dir = CopyWith("can_tags.toml", R"(name = "can"
family = "tag36h11"
[[tag]]
id = 0
size_m = 0.06
p = [0.0, 0.04, 0.0]
q = [1.0, 0.0, 0.0, 0.0]
[[tag]]
id = 0
size_m = 0.06
p = [0.0, 0.0, 0.04]
q = [1.0, 0.0, 0.0, 0.0]
)");
  auto def = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_EQ(def.error().message(),
            (dir / "can_tags.toml").string() + ":9: tag[1].id: tag 0 appears twice in the layout");
  std::filesystem::remove_all(dir);
}

TEST(TrackingConfig, IdOutsideTheFamilyAndShortDistortionAreErrors) {
  auto dir = CopyWith("camera.toml", R"(width_px = 1280
height_px = 720
fx_px = 900.0
fy_px = 900.0
cx_px = 640.0
cy_px = 360.0
distortion = [0.1, 0.0, 0.0, 0.0]
)");
  auto def = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_EQ(def.error().message(),
            (dir / "camera.toml").string() +
                ":7: distortion: expected 5 numbers [k1, k2, p1, p2, k3], found 4");
  dir = CopyWith("table_tags.toml", R"(name = "table"
family = "tag36h11"
[[tag]]
id = 600
size_m = 0.06
p = [0.0, 0.0, 0.0]
q = [1.0, 0.0, 0.0, 0.0]
)");
  def = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_EQ(def.error().message(),
            (dir / "table_tags.toml").string() + ":4: tag[0].id: tag36h11 has ids 0..586");
  std::filesystem::remove_all(dir);
}

// A user's own folder: their camera and layouts (copies of the defaults' under other names) and a
// tracking.toml of `text`.
std::filesystem::path UserFolder(const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kobito_user_tracking_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "layouts");
  const auto data = DefaultDataDir() / "tracking";
  std::filesystem::copy_file(data / "camera.toml", dir / "my_camera.toml");
  std::filesystem::copy_file(data / "table_tags.toml", dir / "layouts/table.toml");
  std::filesystem::copy_file(data / "can_tags.toml", dir / "layouts/can.toml");
  std::ofstream(dir / "tracking.toml") << text;
  return dir;
}

constexpr const char* kFourLines = R"(# my installation
camera = "my_camera.toml"
table_layout = "layouts/table.toml"
can_layout = "layouts/can.toml"
)";

TEST(TrackingConfig, AFourLineUserFileInheritsEverythingElse) {
  const auto dir = UserFolder(kFourLines);
  auto mine = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_TRUE(mine) << mine.error().message();
  auto full = LoadTrackingConfig(DefaultTrackingFile(), 0.08);
  ASSERT_TRUE(full) << full.error().message();
  EXPECT_EQ(mine->camera.fx_px, full->camera.fx_px);
  EXPECT_EQ(mine->table.tags.size(), 8u);
  EXPECT_EQ(mine->can.tags.size(), 5u);
  EXPECT_EQ(mine->detector.family, full->detector.family);
  EXPECT_EQ(mine->detector.roi_decimate, full->detector.roi_decimate);
  EXPECT_EQ(mine->pose.max_turn_rad, full->pose.max_turn_rad);
  EXPECT_EQ(mine->prop.hold_s, full->prop.hold_s);
  // The effective configs are the same but for the files named.
  auto text = EffectiveTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_TRUE(text) << text.error().message();
  EXPECT_NE(text->find("camera = \"" + (dir / "my_camera.toml").string() + "\""), std::string::npos)
      << *text;
  EXPECT_NE(text->find("[detector]"), std::string::npos) << *text;
  std::filesystem::remove_all(dir);
}

TEST(TrackingConfig, AUsersTypoIsRefusedNamingTheirFileAndLine) {
  const auto dir = UserFolder(std::string(kFourLines) + "\n[pose]\nmax_err_pxx = 2.0\n");
  auto def = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_EQ(def.error().message(), (dir / "tracking.toml").string() +
                                       ":7: pose.max_err_pxx: unknown field (misspelt, or not "
                                       "used by this version)");
  std::ofstream(dir / "tracking.toml", std::ios::trunc) << "camera = \"no_such_camera.toml\"\n";
  def = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_FALSE(def);
  EXPECT_TRUE(def.error().message().starts_with((dir / "no_such_camera.toml").string()))
      << def.error().message();
  std::filesystem::remove_all(dir);
}

TEST(TrackingConfig, ThePrintedConfigReloadsToTheSameConfig) {
  const auto dir = UserFolder(std::string(kFourLines) + "[detector]\nquad_decimate = 1.25\n");
  auto text = EffectiveTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_TRUE(text) << text.error().message();
  // Saved anywhere else, the printed text is the same config.
  const auto elsewhere = std::filesystem::temp_directory_path() /
                         ("kobito_printed_tracking_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(elsewhere) << *text;
  auto printed = EffectiveTrackingConfig(elsewhere, 0.08);
  ASSERT_TRUE(printed) << printed.error().message();
  EXPECT_EQ(*printed, *text);
  auto a = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  auto b = LoadTrackingConfig(elsewhere, 0.08);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->detector.quad_decimate, 1.25);
  EXPECT_EQ(b->camera.cx_px, a->camera.cx_px);
  EXPECT_EQ(b->can.tags[3].T_object_tag.q, a->can.tags[3].T_object_tag.q);
  std::filesystem::remove(elsewhere);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kobito::tracking

namespace kobito::tracking {
namespace {

// An OpenCV FileStorage camera file as OpenCV's calibration tools write one.
constexpr const char* kOpenCvYaml = R"(%YAML:1.0
---
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 905.5, 0., 640.25, 0., 906.5, 358.75, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.11, 0.08, 0.0005, -0.0002, -0.015 ]
avg_reprojection_error: 0.21
)";

TEST(TrackingConfig, TrackingTomlMayNameAnOpenCvYamlCamera) {
  std::string tracking;
  {
    std::ifstream in(DefaultDataDir() / "tracking/tracking.toml");
    tracking.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string from = "camera = \"camera.toml\"";
  tracking.replace(tracking.find(from), from.size(), "camera = \"camera.yaml\"");
  const auto dir = CopyWith("tracking.toml", tracking);
  std::ofstream(dir / "camera.yaml") << kOpenCvYaml;
  auto def = LoadTrackingConfig(dir / "tracking.toml", 0.08);
  ASSERT_TRUE(def) << def.error().message();
  EXPECT_EQ(def->camera.width_px, 1280);
  EXPECT_EQ(def->camera.fx_px, 905.5);
  EXPECT_EQ(def->camera.fy_px, 906.5);
  EXPECT_EQ(def->camera.cx_px, 640.25);
  EXPECT_EQ(def->camera.cy_px, 358.75);
  EXPECT_EQ(def->camera.distortion[4], -0.015);
  std::filesystem::remove_all(dir);
}

TEST(TrackingConfig, YamlCameraErrorsNameFileAndField) {
  const auto dir = CopyWith("camera.toml", "");
  auto load = [&](std::string text) {
    std::ofstream(dir / "camera.yaml", std::ios::trunc) << text;
    auto c = LoadCameraModel(dir / "camera.yaml");
    return c ? std::string("loaded") : c.error().message();
  };
  const std::string file = (dir / "camera.yaml").string();
  std::string text = kOpenCvYaml;
  EXPECT_EQ(load(text), "loaded");
  std::string no_size = text;
  no_size.replace(no_size.find("image_width: 1280\n"), 18, "");
  EXPECT_EQ(load(no_size), file + ": image_width: missing");
  std::string eight = text;
  eight.replace(eight.find("cols: 5"), 7, "cols: 8");
  eight.replace(eight.find("-0.015 ]"), 8, "-0.015, 0.0, 0.3, 0.0 ]");
  EXPECT_EQ(load(eight), file +
                             ": distortion_coefficients: coefficient 7 is 0.3 but this runtime's "
                             "model has only k1, k2, p1, p2, k3 (calibrate without the rational "
                             "or thin-prism model)");
  std::string skew = text;
  skew.replace(skew.find("905.5, 0."), 9, "905.5, 2.");
  EXPECT_EQ(load(skew), file +
                            ": camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew: "
                            "this runtime's model has none)");
  // OpenCV would allocate 3 x (2^31 - 1) numbers for a cols that is not a number (found by
  // camera_yaml_fuzz), and a million for rows: 1000000.
  const std::string too_large =
      ": expected an !!opencv-matrix whose rows and cols are whole numbers from 1 to 14";
  std::string cols_text = text;
  cols_text.replace(cols_text.find("cols: 3"), 7, "cols:</data> 3");
  EXPECT_EQ(load(cols_text), file + ": camera_matrix" + too_large);
  std::string million = text;
  million.replace(million.find("rows: 1"), 7, "rows: 1000000");
  EXPECT_EQ(load(million), file + ": distortion_coefficients" + too_large);
  std::string scalar = text;
  scalar.replace(scalar.find("camera_matrix: !!opencv-matrix"), 30, "camera_matrix: 5\nx:");
  EXPECT_EQ(load(scalar), file + ": camera_matrix" + too_large);
  // An empty key makes OpenCV 4.6's YAML parser throw std::length_error (camera_yaml_fuzz).
  std::string empty_key = text;
  empty_key.replace(empty_key.find("cols: 5"), 7, ":clsM-uo 5");
  EXPECT_EQ(load(empty_key), file +
                                 ": not an OpenCV FileStorage file (OpenCV's reader failed: "
                                 "basic_string::_M_create)");
  EXPECT_TRUE(load("image_width: [").starts_with(file + ": not an OpenCV FileStorage file"))
      << load("image_width: [");
  // A NUL byte made OpenCV 4.6's XML reader dereference null (camera_yaml_fuzz): refused first.
  EXPECT_EQ(load(std::string("<?xml version=\"1.0\"?>\n<opencv_storage>\0</opencv_storage>\n", 57)),
            file + ": a NUL byte at byte 38: a camera file is text (YAML, XML or JSON)");
  // OpenCV 4.6's YAML reader looped for ever on these (camera_yaml_fuzz found the first): each
  // is refused, with its line, before it reads them.
  const std::string yaml = "%YAML:1.0\n";
  EXPECT_EQ(load(yaml + "---x: 1\na---\n"),
            file +
                ": line 2: text after '---' on its line: the camera's fields go on the lines "
                "below");
  EXPECT_EQ(load(yaml + "  image_width: 1280\nimage_height---\n"),
            file +
                ": line 2: expected the first field's name at the beginning of the line "
                "(image_width: …)");
  EXPECT_EQ(load(yaml + "---\n{image_width: 1280}\na---\n"),
            file +
                ": line 3: expected the first field's name at the beginning of the line "
                "(image_width: …)");
  EXPECT_EQ(load(text + "---\nimage_width: 1280\n"),
            file + ": line 16: a second document ('---'): a camera file is one document");
  EXPECT_EQ(load(text + "...\n# the end\n-x\n"),
            file +
                ": line 18: text after the end of the document ('...'): a camera file is one "
                "document");
  EXPECT_EQ(load(text + "...\n# fine\n\n"), "loaded");
  // OpenCV 4.6's XML reader dereferenced null at the end of this cut-short file (camera_yaml_fuzz).
  EXPECT_EQ(load("<?xml version=\"1.0\"?>\n<opencv_storage>\n<image_width>\n  <s _id=\n"),
            file +
                ": an XML camera file ends with </opencv_storage>; this one does not (cut "
                "short?)");
  EXPECT_EQ(load(text + "# " + std::string(5000, 'x') + "\n"),
            file + ": line 16 is 5002 bytes long; a camera file's lines are at most 4096");
  std::filesystem::remove_all(dir);
}

TEST(TrackingConfig, YamlCameraRefusesWhatCameraTomlRefuses) {
  const auto dir = CopyWith("camera.toml", "");
  auto load = [&](const std::string& from, const std::string& to) {
    std::string text = kOpenCvYaml;
    if (!from.empty()) text.replace(text.find(from), from.size(), to);
    std::ofstream(dir / "camera.yaml", std::ios::trunc) << text;
    auto c = LoadCameraModel(dir / "camera.yaml");
    return c ? std::string("loaded") : c.error().message();
  };
  const std::string file = (dir / "camera.yaml").string();
  const std::string matrix = file + ": camera_matrix: ";
  // OpenCV reads .nan with its sign bit set.
  for (const auto& [bad, shown] : {std::pair{".nan", "-nan"}, std::pair{".inf", "inf"},
                                   std::pair{"1e308", "1e+308"}, std::pair{"-1.", "-1"}})
    EXPECT_EQ(load("640.25", bad),
              matrix + "principal point cx = " + shown + " is outside the image (0..1280)");
  EXPECT_EQ(load("358.75", "1e308"),
            matrix + "principal point cy = 1e+308 is outside the image (0..720)");
  EXPECT_EQ(load("905.5", "1e308"), matrix + "focal length fx = 1e+308 is outside (0, 100000]");
  EXPECT_EQ(load("-0.11", ".nan"),
            file + ": distortion_coefficients: coefficient 1 is -nan, outside -10..10");
  EXPECT_EQ(load("-0.11", "1e308"),
            file + ": distortion_coefficients: coefficient 1 is 1e+308, outside -10..10");
  std::ofstream(dir / "camera.yaml", std::ios::trunc) << "%YAML:1.0\n---\n- 1\n- 2\n";
  auto root_sequence = LoadCameraModel(dir / "camera.yaml");
  ASSERT_FALSE(root_sequence);
  EXPECT_EQ(root_sequence.error().message(),
            file +
                ": not a camera file: expected a map of image_width, image_height, "
                "camera_matrix and distortion_coefficients at the top level");
  std::filesystem::remove_all(dir);
}

TEST(TrackingConfig, CameraTomlRefusesAbsurdIntrinsics) {
  std::string camera;
  {
    std::ifstream in(DefaultDataDir() / "tracking/camera.toml");
    camera.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (const auto& [from, to, field] : {std::tuple{"fx_px = 910.0", "fx_px = 1e308", "fx_px"},
                                        std::tuple{"cx_px = 641.3", "cx_px = 1e308", "cx_px"},
                                        std::tuple{"cx_px = 641.3", "cx_px = -5.0", "cx_px"}}) {
    std::string text = camera;
    text.replace(text.find(from), std::string(from).size(), to);
    const auto dir = CopyWith("camera.toml", text);
    auto c = LoadCameraModel(dir / "camera.toml");
    ASSERT_FALSE(c) << to;
    EXPECT_TRUE(std::regex_search(c.error().message(),
                                  std::regex(R"(camera\.toml:\d+: )" + std::string(field) + ": ")))
        << c.error().message();
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace kobito::tracking
