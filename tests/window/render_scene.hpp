// The render tests' shared data and synthetic scenes: the default installation, camera frames
// with ground truth, OpenCV's projection to compare against, and a scene of four Kobitos.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "kobito/animation/model.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/window/window.hpp"

namespace kobito::window {

// Mesa and X11 keep process-lifetime allocations that LeakSanitizer would report. They are
// matched by library name (render_scene.cpp), so the GL driver libraries are kept loaded after
// glfwTerminate: an unloaded library's frames cannot be named. Call after creating a window.
void PinGlDriver();

struct Data {
  WorldDef world;
  tracking::TrackingConfig tracking;
  SyntheticSceneDef scene;
  WindowSettings settings;
  animation::Model model;
  glm::dvec2 table_m;
};
const Data& D();  // config/default, loaded once

KobitoWindow MakeWindow(const WindowSettings& settings);  // hidden

// A camera frame of the synthetic scene with its ground truth.
struct Shot {
  tracking::SceneTruth truth;
  tracking::GrayImage image;
};
Shot Render(const tracking::SceneTruth& truth);
Shot FirstShot();  // the scripted scene's first frame

// Where the ray through (undistorted) pixel `px` meets the table top.
glm::dvec3 TableUnderPixel(const tracking::SceneTruth& truth, glm::dvec2 px);
// OpenCV's projection (with the distortion model) of table-frame points.
std::vector<cv::Point2d> ProjectCv(const tracking::SceneTruth& truth,
                                   const std::vector<glm::dvec3>& p_table);
// Every mesh vertex of a Kobito at T_table_body in its rest pose, table frame.
std::vector<glm::dvec3> KobitoVertices(const Pose& T_table_body);

bool KobitoColoured(const ColorImage& img, int x, int y);
double Grey(const ColorImage& img, int x, int y);

// Kobitos in the rest pose. Holds the pose the draws point to: do not copy.
struct Kobitos {
  animation::Pose pose = animation::RestPose(D().model.skeleton);
  std::vector<KobitoDraw> draws;
  Kobitos() = default;
  Kobitos(const Kobitos&) = delete;
  Kobitos& operator=(const Kobitos&) = delete;
  void Add(const glm::dvec3& p_table, double yaw_rad, int colour);
  // Four Kobitos on the table under chosen pixels: the bottom-left and right, where the lens
  // distortion moves points most, and the middle; the fourth lies on its back, head away.
  void AddFour(const tracking::SceneTruth& truth);
};

SceneView SceneOf(const Shot& shot, std::span<const KobitoDraw> kobitos, bool can_present = true);

}  // namespace kobito::window
