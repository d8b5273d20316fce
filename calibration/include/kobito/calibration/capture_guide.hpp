// Live capture of calibration views: which frames to keep (sharp, still, new enough) and what is
// still missing (image regions, distances, tilts), so a technician knows where to hold the board
// next. Pure logic over board detections; the caller supplies each frame's sharpness.
#pragma once

#include <array>
#include <glm/vec2.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/calibration/board.hpp"
#include "kobito/config/camera_calibration_def.hpp"
#include "kobito/tracking/image.hpp"

namespace kobito::calibration {

// The variance of the Laplacian over the bounding box of the view's points: higher is sharper.
double Sharpness(const tracking::GrayImage& image, const BoardView& view);

enum class Verdict {
  kNoBoard,  // too few board points
  kBlurred,  // below min_sharpness
  kMoving,   // moved more than still_px since the last frame (or no last frame)
  kNotNew,   // too close to a captured view and fills nothing missing
  kCaptured,
};

struct FrameCheck {
  Verdict verdict = Verdict::kNoBoard;
  double sharpness = 0;
  double motion_px = 0;  // since the last frame; infinite without one
  double new_px = 0;     // to the nearest captured view; infinite when none shares points
  std::string text;      // one line for the console, e.g. "moving (3.2 px/frame)"
};

// The distance and tilt bins a view falls in (Missing() names them the same way).
constexpr int kDistanceBins = 3, kTiltBins = 5;
std::string_view DistanceName(int bin);  // 0 far, 1 mid-range, 2 near
// 0 facing the camera, 1 left side nearer, 2 right side nearer, 3 top nearer, 4 bottom nearer.
std::string_view TiltName(int bin);

// What the captured views cover, as data for a display (GridText and Missing say it in words).
struct Coverage {
  int cols = 0, rows = 0;
  // Per image region, row by row from the top left: captured board points / points_per_region,
  // at most 1 (1: covered).
  std::vector<double> regions;
  std::array<int, kDistanceBins> distance_views{};  // captured views per distance bin
  std::array<int, kTiltBins> tilt_views{};          // per tilt bin; views between bins in none
};

class CaptureGuide {
 public:
  CaptureGuide(const CaptureSettings& settings, const BoardDef& def, BoardKind kind, int width_px,
               int height_px);

  // Judges the next camera frame's board view and captures it if it is sharp, still and new.
  FrameCheck Offer(const BoardView& view, double sharpness);
  // Records a view chosen by someone else (a folder of images): coverage only, no checks.
  void Add(const BoardView& view);

  const std::vector<BoardView>& views() const { return views_; }
  // All regions, distances and tilts covered and enough views.
  bool Complete() const;
  // What to capture next, e.g. "image regions: top left, bottom right; distances: near; tilts:
  // left edge nearer"; empty when everything is covered.
  std::string Missing() const;
  // The coverage grid as text: captured points per image region.
  std::string GridText() const;
  Coverage GetCoverage() const;
  // Image region `col`, `row` in OpenCV pixels: x from lo.x (inclusive) to hi.x, y likewise.
  std::array<glm::dvec2, 2> RegionBounds(int col, int row) const;
  const CaptureSettings& settings() const { return settings_; }

 private:
  struct Bins {
    int distance = 0;  // 0 far, 1 mid, 2 near
    int tilt = 0;      // 0 frontal, 1 left edge nearer, 2 right, 3 top, 4 bottom; -1 between
  };
  Bins Classify(const BoardView& view) const;
  bool AddsCoverage(const BoardView& view) const;
  size_t RegionOf(const glm::dvec2& p) const;
  void Record(const BoardView& view);

  CaptureSettings settings_;
  int width_px_, height_px_;
  double board_width_m_;
  std::vector<BoardView> views_;
  std::vector<int> region_points_;
  std::array<int, kDistanceBins> distance_views_{};
  std::array<int, kTiltBins> tilt_views_{};
  BoardView last_;
};

}  // namespace kobito::calibration
