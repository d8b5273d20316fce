// `kobito calibrate camera` with its guide window (needs a display): the synthetic board camera
// with --window opens the window, guides and calibrates as on the console alone; --headless and
// --window together are refused.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "../run_kobito.hpp"

namespace kobito::runtime {
namespace {

namespace fs = std::filesystem;
using test_support::RunKobito;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CalibrateCameraWindowCli, SyntheticWithTheWindowCapturesAndCalibrates) {
  const fs::path out = fs::temp_directory_path() / fmt::format("kobito_guide_{}.yaml", ::getpid());
  // Mesa's process-lifetime allocations are not the command's leaks.
  const auto r = RunKobito(
      fmt::format("calibrate camera --source synthetic --synthetic-poses 10 --window --out {}",
                  out.string()),
      "ASAN_OPTIONS=detect_leaks=0");
  ASSERT_EQ(r.exit_code, 0) << r.text;
  EXPECT_FALSE(Has(r.text, "no guide window")) << r.text;
  EXPECT_TRUE(Has(r.text, "frame 1: captured view 1 (")) << r.text;
  EXPECT_TRUE(Has(r.text, "RMS reprojection error 0.")) << r.text;
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);
}

TEST(CalibrateCameraWindowCli, HeadlessAndWindowTogetherAreRefused) {
  const auto r = RunKobito(
      "calibrate camera --source synthetic --headless --window --out /nonexistent/x.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.text;  // bad input
  EXPECT_TRUE(Has(r.text, "--headless excludes --window")) << r.text;
}

}  // namespace
}  // namespace kobito::runtime
