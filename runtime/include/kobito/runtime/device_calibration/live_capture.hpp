// The camera calibration's live capture (`kobito calibrate camera`, docs/calibration.md): frames
// from a camera (or the synthetic board camera) through the capture guide, with guidance on the
// console and, given a window, the guide drawn over the live frame.
#pragma once

#include <string>
#include <vector>

#include "kobito/calibration/board.hpp"
#include "kobito/calibration/capture_guide.hpp"
#include "kobito/config/error.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {

// The views a capture kept (a live one's or a folder's), for the calibration.
struct BoardCapture {
  std::vector<std::string> names;  // per captured view: the file or the frame it came from
  int width_px = 0, height_px = 0;
  int images = 0;  // images or frames looked at
  // Folder: the images where only tags of other ids were seen, and those ids.
  int foreign_images = 0;
  std::vector<int> foreign_ids;  // sorted, each once
};

// Frames from a live source through the guide until it is complete, the source ends, max_frames,
// Ctrl-C or the guide window is closed; captured frames are saved to `save_dir` if given.
Result<BoardCapture> CaptureLive(tracking::FrameSource& source,
                                 calibration::BoardDetector& detector,
                                 calibration::CaptureGuide& guide, int width_px, int height_px,
                                 int max_frames, const std::string& save_dir,
                                 window::KobitoWindow* window);

}  // namespace kobito::runtime
