// Shared set-up of the calibration tests: the default board and settings, and board views made
// by projecting the board through a camera (no rendering) for tests of logic rather than images.
#pragma once

#include <gtest/gtest.h>

#include <random>

#include "kobito/calibration/board.hpp"
#include "kobito/config/camera_calibration_def.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

struct DefaultData {
  BoardDef board;
  CameraCalibrationDef def;
  CameraModel synthetic_camera;  // the camera def.synthetic names
};

inline DefaultData LoadDefaultData() {
  const auto dir = DefaultDataDir() / "calibration";
  auto board = LoadBoard(dir / "board.toml");
  EXPECT_TRUE(board) << board.error().message();
  auto def = LoadCameraCalibrationDef(dir / "camera_calibration.toml");
  EXPECT_TRUE(def) << def.error().message();
  auto camera = tracking::LoadCameraModel(def->synthetic.camera_file);
  EXPECT_TRUE(camera) << camera.error().message();
  return {*board, *def, *camera};
}

// The board points in view at T_camera_board (inside the image, in front of the camera), with
// Gaussian noise of `noise_px`: what a detector would report, without rendering.
inline BoardView ProjectedView(const CameraModel& camera, const BoardDef& board, BoardKind kind,
                               const Pose& T_camera_board, double noise_px, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, noise_px);
  BoardView view;
  const auto points = BoardPoints(board, kind);
  for (size_t id = 0; id < points.size(); ++id) {
    const glm::dvec3 p = T_camera_board * points[id];
    if (p.z <= 0.01) continue;
    glm::dvec2 px = tracking::Project(camera, p);
    if (px.x < 0 || px.y < 0 || px.x > camera.width_px - 1 || px.y > camera.height_px - 1) continue;
    px += glm::dvec2(noise(rng), noise(rng));
    view.point_ids.push_back(int(id));
    view.image_px.push_back(px);
    view.board_m.push_back(points[id]);
  }
  return view;
}

}  // namespace kobito::calibration
