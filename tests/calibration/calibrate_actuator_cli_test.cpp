// `kobito calibrate actuator` as an installation engineer runs it: on the simulated device
// mounted turned and offset, the saved [actuator] section gives the true mount within 1 mm; the
// rest of the calibration file is kept; without a device (or with bad input) a clear message, a
// non-zero exit and no file written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <regex>

#include "../run_kobito.hpp"
#include "kobito/calibration/actuator_calibration.hpp"

namespace kobito::calibration {
namespace {

using test_support::Output;
using test_support::RunKobito;

std::filesystem::path TempFile(const std::string& name) {
  auto file = std::filesystem::temp_directory_path() /
              ("kobito_calibrate_actuator_" + name + "_" + std::to_string(::getpid()) + ".toml");
  std::filesystem::remove(file);
  return file;
}

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The numbers of `key = [a, b, ...]` in the text.
std::vector<double> Numbers(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("\n" + key + " = \\[([^\\]]*)\\]"))) return {};
  std::vector<double> out;
  std::stringstream list(m[1].str());
  for (std::string item; std::getline(list, item, ',');) out.push_back(std::stod(item));
  return out;
}

TEST(CalibrateActuatorCli, RecoversTheSimulatedMountWithinAMillimetre) {
  const auto file = TempFile("sim");
  {
    std::ofstream out(file);
    out << "version = 1\n\n[camera]\ncard = \"synthetic\"\n";
  }
  // Turned 3 degrees, 25 mm right and 18 mm towards the camera.
  const Output r = RunKobito(
      "calibrate actuator --device sim --grid 3x2 --sim-mount 3,0.025,0.018 "
      "--out " +
      file.string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_NE(r.text.find("RMS"), std::string::npos) << r.text;
  const std::string text = Read(file);
  EXPECT_EQ(text.find("version = 1\n\n[camera]\ncard = \"synthetic\"\n"), 0u) << text;
  const std::vector<double> p = Numbers(text, "p"), q = Numbers(text, "q");
  ASSERT_EQ(p.size(), 3u) << text;
  ASSERT_EQ(q.size(), 4u) << text;
  const StageTransform fit =
      StageTransform::FromPose({{p[0], p[1], p[2]}, {q[0], q[1], q[2], q[3]}});
  const StageTransform truth = StageTransform::Similarity(3 * M_PI / 180, 1.0, {0.025, 0.018});
  // Over the whole workspace (the table top minus the drive's 6 cm margin).
  for (glm::dvec2 c : {glm::dvec2(-0.54, -0.34), glm::dvec2(0.54, -0.34), glm::dvec2(-0.54, 0.34),
                       glm::dvec2(0.54, 0.34), glm::dvec2(0, 0)})
    EXPECT_LT(glm::length(fit.ToTable(c) - truth.ToTable(c)), 1e-3)
        << "at stage (" << c.x << ", " << c.y << ")\n"
        << r.text;
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".partial"));
  std::filesystem::remove(file);
}

TEST(CalibrateActuatorCli, WithoutADeviceSaysSoAndWritesNothing) {
  const auto file = TempFile("usb");
  const Output r = RunKobito("calibrate actuator --device usb --out " + file.string());
  EXPECT_EQ(r.exit_code, 1) << r.text;
  EXPECT_NE(r.text.find("kobito calibrate actuator: "), std::string::npos) << r.text;
  EXPECT_TRUE(r.text.find("no device answered") != std::string::npos ||
              r.text.find("libusb") != std::string::npos)
      << r.text;
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(CalibrateActuatorCli, BadArgumentsAreRefused) {
  const auto file = TempFile("bad");
  Output r = RunKobito("calibrate actuator --device sim --grid 1x5 --out " + file.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("--grid 1x5: expected NxM"), std::string::npos) << r.text;
  r = RunKobito("calibrate actuator --device serial --out " + file.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("--device serial: expected sim or usb"), std::string::npos) << r.text;
  r = RunKobito("calibrate actuator --device sim");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("--out FILE is required"), std::string::npos) << r.text;
  EXPECT_FALSE(std::filesystem::exists(file));
}

// The site file is parsed before the stage moves: one that is not valid TOML is named by line
// and column and left as it was, and a [display] table in it (here with a multi-line string
// holding a line "[actuator]") is kept byte for byte.
TEST(CalibrateActuatorCli, TheOutputFileIsParsedBeforeAnyWork) {
  const auto file = TempFile("parsed");
  std::ofstream(file) << "version = 1\n[camera]\ncard = \"synthetic\"\ncard = \"twice\"\n";
  const std::string before = Read(file);
  Output r = RunKobito("calibrate actuator --device sim --grid 3x2 --out " + file.string());
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("--out " + file.string() + ":4:"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("TOML syntax error"), std::string::npos) << r.text;
  EXPECT_EQ(r.text.find("RMS"), std::string::npos) << r.text;  // no point measured
  EXPECT_EQ(Read(file), before);

  const std::string kept = "[display]\nnote = '''\n[actuator]\np = [9.0, 9.0, 9.0]\n'''\n";
  std::ofstream(file) << "version = 1\n\n" << kept;
  r = RunKobito("calibrate actuator --device sim --grid 3x2 --out " + file.string());
  ASSERT_EQ(r.exit_code, 0) << r.text;
  const std::string text = Read(file);
  EXPECT_EQ(text.find("version = 1\n\n" + kept + "\n[actuator]\n# kobito calibrate actuator"), 0u)
      << text;
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace kobito::calibration
