#include "kobito/runtime/device_calibration/blink_test.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace kobito::runtime {

namespace {

// Mean grey of each cell x cell square (the last row and column of cells may be partial).
void CellMeans(const tracking::GrayImage& image, int cell, std::vector<double>& out) {
  const int cw = (image.width + cell - 1) / cell, ch = (image.height + cell - 1) / cell;
  out.assign(size_t(cw) * ch, 0.0);
  std::vector<int> count(out.size(), 0);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const size_t c = size_t(y / cell) * cw + size_t(x / cell);
      out[c] += image.at(x, y);
      ++count[c];
    }
  }
  for (size_t c = 0; c < out.size(); ++c) out[c] /= count[c];
}

double NearestRank(std::vector<double> v, double q) {
  std::ranges::sort(v);
  const auto rank = static_cast<size_t>(std::ceil(q * double(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

}  // namespace

Result<BlinkResult> MeasureBlinkLatency(window::KobitoWindow& window, glm::ivec2 image_px,
                                        tracking::FrameSource& camera,
                                        const std::function<StampNs()>& now, const BlinkTestDef& o,
                                        std::string_view patch_where) {
  tracking::GrayImage patch{image_px.x, image_px.y,
                            std::vector<std::uint8_t>(size_t(image_px.x) * image_px.y, 0)};
  window::SceneView scene;
  scene.can_present = false;
  auto show = [&](bool white) -> Result<void> {
    std::ranges::fill(patch.pixels, white ? 255 : 0);
    scene.frame = window::View(patch);
    window.Draw(scene);
    if (window.PollEvents()) return Fail("Kobito Window", "closed before the blink test ended");
    return {};
  };
  tracking::Frame frame;
  std::vector<StampNs> stamps;
  auto next = [&]() -> Result<void> {
    for (;;) {
      auto status = camera.Next(frame);
      if (!status) return std::unexpected(status.error());
      if (*status == tracking::SourceStatus::kEnd)
        return Fail("camera", "the camera stopped during the blink test");
      // Events every frame: the window stays responsive and Escape ends the test.
      if (window.PollEvents()) return Fail("Kobito Window", "closed before the blink test ended");
      if (*status == tracking::SourceStatus::kFrame) break;
    }
    stamps.push_back(frame.stamp_ns);
    return {};
  };
  const std::string advice = fmt::format(
      "the camera never saw the blink patch at {}: point the camera at the screen so that it sees "
      "a good part of it, keep the room's light off the screen, and check that the camera is the "
      "one filming the screen",
      patch_where);

  // The camera image's cells that see the screen, from the last third of each settled phase.
  std::vector<double> cells, level[2];
  for (int white = 0; white < 2; ++white) {
    if (auto ok = show(white == 1); !ok) return std::unexpected(ok.error());
    const int from = o.settle_frames - std::max(1, o.settle_frames / 3);
    int used = 0;
    for (int i = 0; i < o.settle_frames; ++i) {
      if (auto ok = next(); !ok) return std::unexpected(ok.error());
      if (i < from) continue;
      CellMeans(frame.image, o.cell_px, cells);
      if (level[white].empty()) level[white].assign(cells.size(), 0.0);
      if (cells.size() != level[white].size())
        return Fail("camera", "the camera's frame size changed during the blink test");
      for (size_t c = 0; c < cells.size(); ++c) level[white][c] += cells[c];
      ++used;
    }
    for (double& v : level[white]) v /= used;
  }
  if (level[0].size() != level[1].size())
    return Fail("camera", "the camera's frame size changed during the blink test");
  std::vector<size_t> screen;
  for (size_t c = 0; c < level[0].size(); ++c) {
    if (level[1][c] - level[0][c] >= o.min_contrast) screen.push_back(c);
  }
  BlinkResult r;
  r.cells = static_cast<int>(level[0].size());
  r.screen_cells = static_cast<int>(screen.size());
  if (r.screen_cells < o.min_cells)
    return Fail("camera", fmt::format("{} ({} of {} camera image cells brightened by {:.0f} grey "
                                      "levels or more when the screen went from black to white)",
                                      advice, r.screen_cells, r.cells, o.min_contrast));

  // A frame sees white when most screen cells are nearer their white level than their black.
  auto sees_white = [&] {
    CellMeans(frame.image, o.cell_px, cells);
    size_t bright = 0;
    for (size_t c : screen) bright += cells[c] > (level[0][c] + level[1][c]) / 2 ? 1 : 0;
    return 2 * bright > screen.size();
  };
  bool white = true;
  for (int b = 0; b < o.blinks; ++b) {
    white = !white;
    if (auto ok = show(white); !ok) return std::unexpected(ok.error());
    const StampNs shown = now();
    bool seen = false;
    for (int i = 0; i < o.max_wait_frames && !seen; ++i) {
      if (auto ok = next(); !ok) return std::unexpected(ok.error());
      // A frame exposed before the flip cannot show it.
      seen = frame.stamp_ns >= shown && sees_white() == white;
    }
    if (!seen)
      return Fail("camera",
                  fmt::format("{} (flip {} of {} to {} not seen within {} frames)", advice, b + 1,
                              o.blinks, white ? "white" : "black", o.max_wait_frames));
    r.latency_ms.push_back(double(frame.stamp_ns - shown) * 1e-6);
    for (int i = 0; i < o.hold_frames; ++i) {
      if (auto ok = next(); !ok) return std::unexpected(ok.error());
    }
  }
  std::vector<double> intervals;
  for (size_t i = 1; i < stamps.size(); ++i) intervals.push_back(double(stamps[i] - stamps[i - 1]));
  r.frame_ms = NearestRank(intervals, 0.5) * 1e-6;
  r.median_ms = NearestRank(r.latency_ms, 0.5);
  r.p90_ms = NearestRank(r.latency_ms, 0.9);
  if (r.frame_ms > 0)
    r.median_frames = r.median_ms / r.frame_ms, r.p90_frames = r.p90_ms / r.frame_ms;
  return r;
}

}  // namespace kobito::runtime
