// Synthetic views of a calibration board through a known camera, for tests and for
// `kobito calibrate camera --source synthetic`: the board's exact geometry (no texture
// resampling) seen through the camera's lens distortion, with blur, exposure and sensor noise.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <memory>
#include <vector>

#include "kobito/calibration/board.hpp"
#include "kobito/config/camera_calibration_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

class BoardRenderer {
 public:
  static Result<BoardRenderer> Create(const BoardDef& def, BoardKind kind,
                                      const CameraModel& camera, const BoardLook& look);
  ~BoardRenderer();
  BoardRenderer(BoardRenderer&&) noexcept;
  BoardRenderer& operator=(BoardRenderer&&) noexcept;

  // The image of the board (on its sheet of paper) at T_camera_board. Pixels on an edge are
  // supersampled 4 x 4 through the lens model; blur, exposure and noise are drawn from `seed`.
  tracking::GrayImage Render(const Pose& T_camera_board, std::uint64_t seed) const;

 private:
  struct Impl;
  explicit BoardRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// `count` board poses (T_camera_board) a careful technician would capture: the board over every
// part of the image, near, mid-range and far, facing the camera and tilted 30-45 degrees each
// way, turned a little about its normal. The chessboard stays wholly in view; the AprilGrid is
// sometimes cut by the image border. Deterministic for a seed.
std::vector<Pose> ScriptedBoardPoses(const CameraModel& camera, const BoardDef& def, BoardKind kind,
                                     int count, std::uint32_t seed);

// A camera that films the scripted poses, each for `frames_per_view` frames (fresh noise each),
// at 30 frames/s from `start_ns`; ends after the last pose.
Result<std::unique_ptr<tracking::FrameSource>> OpenSyntheticBoardSource(
    const BoardDef& def, BoardKind kind, const CameraModel& camera, const BoardLook& look,
    std::uint32_t seed, int poses, int frames_per_view, StampNs start_ns);

}  // namespace kobito::calibration
