#include "render_scene.hpp"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/quaternion.hpp>
#include <opencv2/calib3d.hpp>

#include "../opencv_projection.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/projection.hpp"

extern "C" const char* __lsan_default_suppressions() {
  return "leak:libGLX_mesa.so\nleak:swrast_dri.so\nleak:libLLVM\nleak:libX11.so\n";
}

namespace kobito::window {

namespace kt = kobito::tracking;

void PinGlDriver() {
  for (const char* lib : {"libGLX_mesa.so.0", "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so"})
    dlopen(lib, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
}

const Data& D() {
  static const Data data = [] {
    const auto dir = DefaultDataDir();
    Data d;
    auto world = LoadWorldDef(dir / "world.toml");
    EXPECT_TRUE(world) << world.error().message();
    d.world = *world;
    auto tracking = kt::LoadTrackingConfig(dir / "tracking/tracking.toml", d.world.can_size_m);
    EXPECT_TRUE(tracking) << tracking.error().message();
    d.tracking = *tracking;
    auto scene = LoadSyntheticSceneDef(dir / "tracking/synthetic.toml");
    EXPECT_TRUE(scene) << scene.error().message();
    d.scene = *scene;
    auto settings = LoadWindowSettings(dir / "window.toml");
    EXPECT_TRUE(settings) << settings.error().message();
    d.settings = *settings;
    auto model = animation::LoadModel(dir / "models/kobito.gltf");
    EXPECT_TRUE(model) << model.error().message();
    d.model = *model;
    d.table_m = {d.world.table_size_m.x, d.world.table_size_m.z};
    return d;
  }();
  return data;
}

KobitoWindow MakeWindow(const WindowSettings& settings) {
  auto w = KobitoWindow::Create(settings, D().tracking.camera, D().model, D().table_m,
                                Presentation::kHidden);
  if (!w) ADD_FAILURE() << w.error().message();
  return std::move(*w);
}

Shot Render(const kt::SceneTruth& truth) {
  static const auto renderer = [] {
    auto r = kt::SceneRenderer::Create(D().tracking, D().scene.look, D().table_m);
    EXPECT_TRUE(r) << r.error().message();
    return std::move(*r);
  }();
  return {truth, renderer.Render(truth, 7)};
}

Shot FirstShot() { return Render(kt::ScriptedTruth(D().scene.motion, D().tracking.can_size_m, 0)); }

glm::dvec3 TableUnderPixel(const kt::SceneTruth& truth, glm::dvec2 px) {
  const auto& c = D().tracking.camera;
  const cv::Matx33d K(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  std::vector<cv::Point2d> in{{px.x, px.y}}, out;
  cv::undistortPoints(in, out, K, std::vector<double>(c.distortion.begin(), c.distortion.end()));
  const glm::dvec3 dir = truth.T_table_camera.q * glm::dvec3(out[0].x, out[0].y, 1.0);
  const glm::dvec3 eye = truth.T_table_camera.p;
  return eye - dir * (eye.y / dir.y);
}

std::vector<cv::Point2d> ProjectCv(const kt::SceneTruth& truth,
                                   const std::vector<glm::dvec3>& p_table) {
  return test_support::ProjectWithOpenCv(D().tracking.camera, kt::Inverse(truth.T_table_camera),
                                         p_table);
}

std::vector<glm::dvec3> KobitoVertices(const Pose& T_table_body) {
  const auto& m = D().model;
  const animation::Pose pose = animation::RestPose(m.skeleton);
  std::vector<glm::dmat4> T_body_joint(m.skeleton.size());
  animation::BodyTransforms(m.skeleton, pose, T_body_joint);
  std::vector<glm::dvec3> out;
  for (size_t j = 0; j < m.meshes.size(); ++j) {
    for (const auto& v : m.meshes[j].positions_m)
      out.push_back(T_table_body * glm::dvec3(T_body_joint[j] * glm::dvec4(v, 1.0)));
  }
  return out;
}

bool KobitoColoured(const ColorImage& img, int x, int y) {
  const uint8_t* p = &img.bgr[(size_t(y) * img.width_px + x) * 3];
  return std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 40;
}

double Grey(const ColorImage& img, int x, int y) {
  const uint8_t* p = &img.bgr[(size_t(y) * img.width_px + x) * 3];
  return (p[0] + p[1] + p[2]) / 3.0;
}

void Kobitos::Add(const glm::dvec3& p_table, double yaw_rad, int colour) {
  draws.push_back({Pose{p_table, glm::angleAxis(yaw_rad, glm::dvec3(0, 1, 0))}, &pose, colour});
}

void Kobitos::AddFour(const kt::SceneTruth& truth) {
  const glm::dvec2 feet_px[] = {{110, 640}, {1150, 600}, {420, 430}};
  for (int i = 0; i < 3; ++i) Add(TableUnderPixel(truth, feet_px[i]), 0.6 * i - 0.4, i);
  const glm::dvec3 lying_at = TableUnderPixel(truth, {860, 440}) + glm::dvec3(0, 0.01, 0);
  draws.push_back(
      {Pose{lying_at, glm::angleAxis(-glm::half_pi<double>(), glm::dvec3(1, 0, 0))}, &pose, 0});
  for (const auto& k : draws)
    EXPECT_GT(glm::distance(k.T_table_body.p, truth.T_table_can.p), 0.12)
        << "test scene: Kobito on the can";
}

SceneView SceneOf(const Shot& shot, std::span<const KobitoDraw> kobitos, bool can_present) {
  return {View(shot.image),
          kt::Inverse(shot.truth.T_table_camera),
          shot.truth.T_table_can,
          D().tracking.can_size_m,
          can_present,
          kobitos};
}

}  // namespace kobito::window
