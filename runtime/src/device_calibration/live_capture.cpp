#include "kobito/runtime/device_calibration/live_capture.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <span>

#include "kobito/calibration/image_file.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/runtime/stop_signals.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;
namespace tr = kobito::tracking;

// The guide window's view of one frame: the regions shaded by coverage, the frame's board points
// and a text panel with the frame's verdict and what the views cover.
class GuideDisplay {
 public:
  explicit GuideDisplay(window::KobitoWindow& window) : window_(window) {}

  // Draws `frame` with the guide's state after `check`; false once the user closed the window.
  bool Show(const tr::Frame& frame, const cal::BoardView& view, const cal::FrameCheck& check,
            const cal::CaptureGuide& guide) {
    // A capture flashes a border for a few frames, long enough to be seen.
    flash_left_ = check.verdict == cal::Verdict::kCaptured ? guide.settings().flash_frames
                                                           : std::max(0, flash_left_ - 1);
    const cal::Coverage c = guide.GetCoverage();
    regions_.clear();
    for (int row = 0; row < c.rows; ++row)
      for (int col = 0; col < c.cols; ++col) {
        const auto [lo, hi] = guide.RegionBounds(col, row);
        regions_.push_back({lo, hi, c.regions[size_t(row * c.cols + col)]});
      }
    auto bins = [](std::span<const int> views, std::string_view (*name)(int)) {
      std::string s;
      for (size_t i = 0; i < views.size(); ++i)
        s += fmt::format("{}{} {}", i ? ", " : "", name(int(i)), views[i]);
      return s;
    };
    const std::string missing = guide.Missing();
    lines_ = {
        check.text,
        fmt::format("captured {}/{} views", guide.views().size(), guide.settings().enough_views),
        "distances (views): " + bins(c.distance_views, cal::DistanceName),
        "tilts (views): " + bins(c.tilt_views, cal::TiltName),
        missing.empty() ? std::string("coverage complete") : "still needed: " + missing,
        "Esc: end the capture and calibrate"};
    const window::GuideView guide_view{
        .regions = regions_, .points_px = view.image_px, .lines = lines_, .flash = flash_left_ > 0};
    window::SceneView scene;  // the frame and the guide only: no Kobitos, no can
    scene.frame = window::View(frame.image);
    scene.can_present = false;
    scene.overlay.guide = &guide_view;
    window_.Draw(scene);
    return !window_.PollEvents();
  }

 private:
  window::KobitoWindow& window_;
  std::vector<window::GuideRegion> regions_;
  std::vector<std::string> lines_;
  int flash_left_ = 0;
};

}  // namespace

Result<BoardCapture> CaptureLive(tr::FrameSource& source, cal::BoardDetector& detector,
                                 cal::CaptureGuide& guide, int width_px, int height_px,
                                 int max_frames, const std::string& save_dir,
                                 window::KobitoWindow* window) {
  BoardCapture c;
  c.width_px = width_px, c.height_px = height_px;
  const StopSignals
      stop;  // Ctrl-C or SIGTERM ends the capture early; what was captured is calibrated
  tr::Frame frame;
  auto last_print = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  cal::Verdict last_verdict = cal::Verdict::kCaptured;
  std::optional<GuideDisplay> display;
  if (window) display.emplace(*window);
  fmt::print("Hold the board still in view; move it after each capture. Still needed: {}\n",
             guide.Missing());
  while (!guide.Complete() && (max_frames == 0 || c.images < max_frames) && !StopRequested()) {
    auto status = source.Next(frame);
    if (!status) return std::unexpected(status.error());
    if (*status == tr::SourceStatus::kEnd) break;
    if (*status == tr::SourceStatus::kWaiting) {
      if (window && window->PollEvents()) break;  // Esc works while the camera stalls too
      continue;
    }
    ++c.images;
    const cal::BoardView view = detector.Detect(frame.image);
    const cal::FrameCheck check = guide.Offer(view, cal::Sharpness(frame.image, view));
    const auto now = std::chrono::steady_clock::now();
    if (check.verdict == cal::Verdict::kCaptured) {
      const std::string name = fmt::format("frame {}", frame.index);
      c.names.push_back(name);
      fmt::print("{}: {}\n", name, check.text);
      if (!save_dir.empty()) {
        auto png = cal::EncodePng(frame.image);
        if (!png) return std::unexpected(png.error());
        const auto file =
            std::filesystem::path(save_dir) / fmt::format("view_{:03}.png", guide.views().size());
        auto w = WriteFileAtomically(file, *png, "the view");
        if (!w) return std::unexpected(w.error());
      }
      const std::string missing = guide.Missing();
      if (!missing.empty()) fmt::print("  still needed: {}\n", missing);
      fmt::print("{}", guide.GridText());
      last_print = now;
    } else if (check.verdict != last_verdict || now - last_print >= std::chrono::seconds(1)) {
      // Status when it changes, at most once a second otherwise.
      fmt::print("frame {}: {}\n", frame.index, check.text);
      last_print = now;
    }
    last_verdict = check.verdict;
    std::fflush(stdout);
    if (display && !display->Show(frame, view, check, guide)) break;
  }
  if (guide.Complete()) fmt::print("coverage complete: {} views\n", guide.views().size());
  return c;
}

}  // namespace kobito::runtime
