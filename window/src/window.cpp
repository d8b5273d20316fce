// The Kobito Window: the GLFW window, drawing a scene over its camera frame, read-backs and input.
#include "kobito/window/window.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "pointer.hpp"
#include "window_impl.hpp"

namespace kobito::window {
namespace {

// GLFW reports errors through a callback; the last one is kept for the Error returned.
std::string g_glfw_error;
// GLFW (and so the X display connection) is started once per process and ended at exit: closing
// a display connection can make the X server reset (Xvfb does by default when its last client
// leaves), and a window opened right after would find no display.
bool g_glfw_started = false;

void OnGlfwError(int code, const char* text) {
  g_glfw_error = fmt::format("{} (GLFW 0x{:x})", text, code);
}

Result<void> StartGlfw() {
  glfwSetErrorCallback(OnGlfwError);
  g_glfw_error = "no message from GLFW";
  if (!g_glfw_started) {
    if (!glfwInit()) return Fail("Kobito Window", "cannot start GLFW: " + g_glfw_error);
    g_glfw_started = true;
    std::atexit(glfwTerminate);
  }
  return {};
}

bool AnyOn(const OverlayToggles& t) { return !(t == OverlayToggles{}); }

glm::dmat4 Matrix(const Pose& T) {
  glm::dmat4 m = glm::mat4_cast(T.q);
  m[3] = glm::dvec4(T.p, 1.0);
  return m;
}

bool Finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool Finite(const glm::dquat& q) { return std::isfinite(q.w) && Finite(glm::dvec3(q.x, q.y, q.z)); }
bool Finite(const Pose& T) { return Finite(T.p) && Finite(T.q); }
bool Finite(const animation::Pose& pose) {
  return Finite(pose.root_m) &&
         std::all_of(pose.local_rotations.begin(), pose.local_rotations.end(),
                     [](const glm::dquat& q) { return Finite(q); });
}

// OpenGL clip space from the camera frame (x right, y down, z forward) for the ideal pinhole,
// into a buffer covering pixels origin .. origin + size. Image rows map to GL rows unflipped
// (row 0 at GL y = 0), so textures and read-backs keep the image's row order.
glm::dmat4 PinholeProjection(const CameraModel& c, glm::ivec2 origin, glm::ivec2 size,
                             double near_m, double far_m) {
  glm::dmat4 p(0.0);
  p[0][0] = 2.0 * c.fx_px / size.x;
  p[1][1] = 2.0 * c.fy_px / size.y;
  p[2][0] = 2.0 * (c.cx_px - origin.x + 0.5) / size.x - 1.0;
  p[2][1] = 2.0 * (c.cy_px - origin.y + 0.5) / size.y - 1.0;
  p[2][2] = (far_m + near_m) / (far_m - near_m);
  p[2][3] = 1.0;
  p[3][2] = -2.0 * far_m * near_m / (far_m - near_m);
  return p;
}

}  // namespace

void KobitoWindow::Impl::OnKey(GLFWwindow* window, int key, int /*scancode*/, int action,
                               int /*mods*/) {
  if (action != GLFW_PRESS) return;
  OverlayToggles& t = static_cast<Impl*>(glfwGetWindowUserPointer(window))->toggles;
  bool* const layers[] = {&t.tags, &t.axes, &t.shapes, &t.labels, &t.timing};  // keys 1-5
  if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(window, GLFW_TRUE);
  if (key == GLFW_KEY_F1) t.panel = !t.panel;
  if (key == GLFW_KEY_0 || key == GLFW_KEY_KP_0) t = {};
  for (int i = 0; i < 5; ++i) {
    if (key == GLFW_KEY_1 + i || key == GLFW_KEY_KP_1 + i) *layers[i] = !*layers[i];
  }
}

void KobitoWindow::Impl::OnMouseButton(GLFWwindow* window, int button, int action, int /*mods*/) {
  Impl& m = *static_cast<Impl*>(glfwGetWindowUserPointer(window));
  if (button < 0 || button >= int(m.buttons_down.size())) return;
  const auto b = size_t(button);
  if (action == GLFW_PRESS) {
    m.buttons_down[b] = m.buttons_pressed[b] = true;
    // A press on the overlay's panel is the panel's, one on the bars nobody's.
    if (button == GLFW_MOUSE_BUTTON_LEFT)
      m.held = !(m.overlay_drawn && m.overlay->WantsMouse()) && m.CursorPixel().has_value();
  } else if (action == GLFW_RELEASE) {
    m.buttons_down[b] = false;
    if (button == GLFW_MOUSE_BUTTON_LEFT) m.held = false;
  }
}

glm::ivec2 KobitoWindow::Impl::FramebufferSize() const {
  glm::ivec2 size(0);
  glfwGetFramebufferSize(window, &size.x, &size.y);
  return size;
}

// The image pixel under the cursor, through the display mapping Present draws with.
std::optional<glm::dvec2> KobitoWindow::Impl::CursorPixel() const {
  double x = 0, y = 0;
  glfwGetCursorPos(window, &x, &y);
  int w = 0, h = 0;
  glfwGetWindowSize(window, &w, &h);
  const glm::ivec2 fb = FramebufferSize();
  if (w <= 0 || h <= 0) return std::nullopt;
  const glm::ivec2 image(camera.width_px, camera.height_px);
  // Cursor positions are in screen coordinates, which differ from pixels on HiDPI displays.
  return ImagePixelAt(ScreenFromImage(settings.display, image, fb), image,
                      {x * fb.x / double(w), y * fb.y / double(h)});
}

// While the button is held the cursor is followed beyond the window (X grabs the pointer then).
void KobitoWindow::Impl::UpdatePointer() {
  cursor_px.reset();
  pointer_on_table.reset();
  if (!held && !glfwGetWindowAttrib(window, GLFW_HOVERED)) return;
  cursor_px = CursorPixel();
  if (cursor_px && last_T_camera_table)
    pointer_on_table = TableUnderPixel(camera, *last_T_camera_table, *cursor_px);
}

// Calls draw_joint(T_table_joint, index range, colour index) for every joint with geometry of
// every Kobito with a finite pose.
template <class DrawJoint>
void KobitoWindow::Impl::ForEachJoint(const SceneView& scene, DrawJoint&& draw_joint) {
  for (const KobitoDraw& k : scene.kobitos) {
    if (!Finite(k.T_table_body) || !Finite(*k.pose)) continue;
    animation::BodyTransforms(skeleton, *k.pose, T_body_joint);
    const glm::dmat4 T_table_body = Matrix(k.T_table_body);
    for (size_t j = 0; j < joint_ranges.size(); ++j) {
      if (joint_ranges[j].count > 0)
        draw_joint(T_table_body * T_body_joint[j], joint_ranges[j], k.colour);
    }
  }
}

// Draws the rows of warp-grid cells that can hold CG: those meeting the CG buffer's y range of the
// Kobitos' boxes and the shadow footprints (catcher_vertices), or all rows when a point is behind
// the near plane. Elsewhere the output image keeps the frame.
void KobitoWindow::Impl::DrawCgRows(const SceneView& scene, const glm::dmat4& T_camera_table) {
  glm::dvec2 cg(1e30, -1e30);
  bool all_rows = false;
  auto extend = [&](const glm::dvec3& p_table) {
    const glm::dvec3 p(T_camera_table * glm::dvec4(p_table, 1.0));
    if (p.z < settings.near_m) {
      all_rows = true;
      return;
    }
    const double y = camera.fy_px * p.y / p.z + camera.cy_px - warp.origin_px.y;
    cg = {std::min(cg.x, y), std::max(cg.y, y)};
  };
  for (const KobitoDraw& k : scene.kobitos) {
    if (!Finite(k.T_table_body) || !Finite(*k.pose)) continue;
    for (const glm::dvec3& corner : kobito_box) extend(k.T_table_body * corner);
  }
  for (const glm::vec3& v : catcher_vertices) extend(glm::dvec3(v));
  int first = 0, last = static_cast<int>(band_rows_px.size()) - 1;
  if (!all_rows) {
    while (first <= last && band_rows_px[size_t(first)].y < cg.x - 2) ++first;
    while (last >= first && band_rows_px[size_t(last)].x > cg.y + 2) --last;
  }
  if (first > last) return;
  const auto per_row = static_cast<size_t>(6 * (warp.columns - 1));
  glBindVertexArray(warp_vao.get());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(per_row * size_t(last - first + 1)),
                 GL_UNSIGNED_INT,
                 reinterpret_cast<void*>(per_row * size_t(first) * sizeof(uint32_t)));
}

// The output image through the display mapping into `framebuffer` (0: the window's).
void KobitoWindow::Impl::DrawScreen(GLuint framebuffer, glm::ivec2 size_px) {
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, size_px.x, size_px.y);
  const glm::ivec2 image(camera.width_px, camera.height_px);
  const glm::dmat3 screen_from_image = ScreenFromImage(settings.display, image, size_px);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  if (!(std::abs(glm::determinant(screen_from_image)) > 0)) return;  // minimised
  const glm::dmat3 uv_from_screen = glm::dmat3(1.0 / image.x, 0, 0, 0, 1.0 / image.y, 0, 0, 0, 1) *
                                    glm::inverse(screen_from_image);
  glUseProgram(present.get());
  glUniformMatrix3fv(u.present_uv, 1, GL_FALSE, glm::value_ptr(glm::mat3(uv_from_screen)));
  glUniform1f(u.present_height, static_cast<float>(size_px.y));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, output_colour.get());
  glUniform1i(u.present_image, 0);
  glBindVertexArray(present_vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void KobitoWindow::Impl::Present() {
  DrawScreen(0, FramebufferSize());
  glfwSwapBuffers(window);
}

Result<std::vector<MonitorInfo>> ListMonitors() {
  if (auto ok = StartGlfw(); !ok) return std::unexpected(ok.error());
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  GLFWmonitor* primary = glfwGetPrimaryMonitor();
  std::vector<MonitorInfo> out;
  for (int i = 0; i < count; ++i) {
    const GLFWvidmode* mode = glfwGetVideoMode(monitors[i]);
    const char* name = glfwGetMonitorName(monitors[i]);
    out.push_back({.index = i,
                   .name = name ? name : "",
                   .mode_px = mode ? glm::ivec2(mode->width, mode->height) : glm::ivec2(0),
                   .refresh_hz = mode ? mode->refreshRate : 0,
                   .primary = monitors[i] == primary});
  }
  return out;
}

KobitoWindow::KobitoWindow(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
KobitoWindow::~KobitoWindow() = default;
KobitoWindow::KobitoWindow(KobitoWindow&&) noexcept = default;
KobitoWindow& KobitoWindow::operator=(KobitoWindow&&) noexcept = default;

Result<KobitoWindow> KobitoWindow::Create(const WindowSettings& settings, const CameraModel& camera,
                                          const animation::Model& model, glm::dvec2 table_size_m,
                                          Presentation presentation) {
  if (auto ok = StartGlfw(); !ok) return std::unexpected(ok.error());
  auto impl = std::make_unique<Impl>();
  impl->presentation = presentation;
  impl->settings = settings;
  impl->camera = camera;
  impl->skeleton = model.skeleton;
  impl->T_body_joint.resize(model.skeleton.size());

  GLFWmonitor* monitor = nullptr;
  glm::ivec2 size = settings.size_px;
  if (settings.fullscreen && presentation == Presentation::kVisible) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    if (settings.monitor >= count)
      return Fail("Kobito Window", fmt::format("monitor {} is not connected ({} monitor(s) found)",
                                               settings.monitor, count));
    monitor = monitors[settings.monitor];
    const GLFWvidmode* mode = glfwGetVideoMode(monitor);
    size = {mode->width, mode->height};
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, presentation == Presentation::kVisible ? GLFW_TRUE : GLFW_FALSE);
  impl->window = glfwCreateWindow(size.x, size.y, settings.title.c_str(), monitor, nullptr);
  if (!impl->window)
    return Fail("Kobito Window", "cannot open an OpenGL 3.3 core window: " + g_glfw_error);
  glfwMakeContextCurrent(impl->window);
  glfwSetWindowUserPointer(impl->window, impl.get());
  glfwSetKeyCallback(impl->window, Impl::OnKey);
  glfwSetMouseButtonCallback(impl->window, Impl::OnMouseButton);
  glfwSwapInterval(settings.vsync ? 1 : 0);

  impl->warp = MakeLensWarp(camera, 16);
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (impl->warp.size_px.x > max_size || impl->warp.size_px.y > max_size ||
      settings.map_px > max_size)
    return Fail(
        "Kobito Window",
        fmt::format("the CG buffer ({}x{}) or shadow map ({}) exceeds GL's texture limit {}",
                    impl->warp.size_px.x, impl->warp.size_px.y, settings.map_px, max_size));
  impl->projection = PinholeProjection(camera, impl->warp.origin_px, impl->warp.size_px,
                                       settings.near_m, settings.far_m);
  if (auto ok = impl->BuildPrograms(); !ok) return std::unexpected(ok.error());
  impl->UploadMeshes(model);
  impl->UploadCatcher(model, table_size_m);
  impl->catcher_vertices.reserve(6 * 16);
  impl->UploadWarp();
  if (auto ok = impl->MakeTargets(); !ok) return std::unexpected(ok.error());
  impl->FitShadow(table_size_m);
  auto overlay = DebugOverlay::Create(settings, camera, impl->warp, impl->head_m);
  if (!overlay) return std::unexpected(overlay.error());
  impl->overlay = std::move(*overlay);
  if (const GLenum err = glGetError(); err != GL_NO_ERROR)
    return Fail("Kobito Window", fmt::format("OpenGL error 0x{:x} while setting up", err));
  return KobitoWindow(std::move(impl));
}

DrawStats KobitoWindow::Draw(const SceneView& scene) {
  Impl& m = *impl_;
  const auto start = std::chrono::steady_clock::now();
  assert(scene.frame.width_px == m.camera.width_px && scene.frame.height_px == m.camera.height_px);
  assert(scene.frame.channels == 1 || scene.frame.channels == 3);
  assert(scene.frame.pixels.size() ==
         size_t(scene.frame.width_px) * scene.frame.height_px * scene.frame.channels);
  DrawStats stats;
  for (const KobitoDraw& k : scene.kobitos) {
    assert(k.pose && k.pose->local_rotations.size() == m.skeleton.size());
    (Finite(k.T_table_body) && Finite(*k.pose) ? stats.kobitos_drawn : stats.kobitos_skipped) += 1;
  }
  glfwMakeContextCurrent(m.window);
  m.UploadBackground(scene.frame);

  const glm::dmat4 T_camera_table = Matrix(scene.T_camera_table);
  const glm::dmat4 T_table_can =
      Matrix(scene.T_table_can) * glm::scale(glm::dmat4(1.0), glm::dvec3(scene.can_size_m));
  const bool can = scene.can_present && Finite(scene.T_table_can);
  auto set_matrix = [](GLint location, const glm::dmat4& mat) {
    glUniformMatrix4fv(location, 1, GL_FALSE, glm::value_ptr(glm::mat4(mat)));
  };
  auto draw_range = [](const IndexRange& r) {
    glDrawElements(GL_TRIANGLES, r.count, GL_UNSIGNED_INT, reinterpret_cast<void*>(r.first_byte));
  };

  // 1. Shadow map: Kobitos (and the can) seen from the light.
  glBindFramebuffer(GL_FRAMEBUFFER, m.shadow_fbo.get());
  glViewport(0, 0, m.settings.map_px, m.settings.map_px);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.5f, 4.0f);
  glUseProgram(m.depth.get());
  glBindVertexArray(m.mesh_vao.get());
  m.ForEachJoint(scene, [&](const glm::dmat4& T_table_joint, const IndexRange& r, int) {
    set_matrix(m.u.depth_clip, m.light_clip_from_table * T_table_joint);
    draw_range(r);
  });
  if (can && m.settings.can_casts) {
    set_matrix(m.u.depth_clip, m.light_clip_from_table * T_table_can);
    draw_range(m.cube);
  }
  glDisable(GL_POLYGON_OFFSET_FILL);

  // 2. CG through the ideal pinhole: can depth, lit Kobitos, then the shadow catcher.
  const glm::dmat4 clip_from_table = m.projection * T_camera_table;
  glBindFramebuffer(GL_FRAMEBUFFER, m.cg_fbo.get());
  glViewport(0, 0, m.warp.size_px.x, m.warp.size_px.y);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  if (can) {
    glUseProgram(m.depth.get());
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    set_matrix(m.u.depth_clip, clip_from_table * T_table_can);
    draw_range(m.cube);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }
  glUseProgram(m.kobito.get());
  const glm::vec3 light_camera(glm::dmat3(T_camera_table) * m.settings.light_dir);
  glUniform3fv(m.u.kobito_light, 1, glm::value_ptr(light_camera));
  glUniform1f(m.u.kobito_ambient, static_cast<float>(m.settings.ambient));
  const auto& colours = m.settings.kobito_colours;
  m.ForEachJoint(scene, [&](const glm::dmat4& T_table_joint, const IndexRange& r, int colour) {
    const glm::dmat4 T_camera_joint = T_camera_table * T_table_joint;
    set_matrix(m.u.kobito_clip, m.projection * T_camera_joint);
    glUniformMatrix3fv(m.u.kobito_normal, 1, GL_FALSE,
                       glm::value_ptr(glm::mat3(glm::dmat3(T_camera_joint))));
    const auto n = static_cast<int>(colours.size());
    glUniform3fv(m.u.kobito_colour, 1,
                 glm::value_ptr(glm::vec3(colours[static_cast<size_t>(((colour % n) + n) % n)])));
    draw_range(r);
  });
  glUseProgram(m.catcher.get());
  set_matrix(m.u.catcher_clip, clip_from_table);
  set_matrix(m.u.catcher_shadow, m.shadow_from_table);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m.shadow_map.get());
  glUniform1i(m.u.catcher_map, 0);
  glUniform2f(m.u.catcher_kernel, static_cast<float>(m.kernel_uv), static_cast<float>(m.kernel_uv));
  glUniform1f(m.u.catcher_darkness, static_cast<float>(m.settings.darkness));
  glUniform1f(m.u.catcher_bias, 1e-4f);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  // Footprints may overlap: the stencil lets each table pixel be darkened once.
  m.catcher_vertices.clear();
  for (const KobitoDraw& k : scene.kobitos) {
    if (Finite(k.T_table_body) && Finite(*k.pose))
      m.AddFootprint(Matrix(k.T_table_body), m.kobito_box);
  }
  if (can && m.settings.can_casts) m.AddFootprint(T_table_can, kUnitCube);
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_EQUAL, 0, 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_INCR);
  glBindVertexArray(m.catcher_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, m.catcher_vbo.get());
  glBufferData(GL_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(m.catcher_vertices.size() * sizeof(glm::vec3)),
               m.catcher_vertices.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(m.catcher_vertices.size()));
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glDisable(GL_DEPTH_TEST);

  // 3. Composite through the lens warp into the output image.
  glBindFramebuffer(GL_FRAMEBUFFER, m.output_fbo.get());
  glViewport(0, 0, m.camera.width_px, m.camera.height_px);
  glUseProgram(m.composite.get());
  glUniform2f(m.u.composite_output, static_cast<float>(m.camera.width_px),
              static_cast<float>(m.camera.height_px));
  glUniform2f(m.u.composite_buffer, static_cast<float>(m.warp.size_px.x),
              static_cast<float>(m.warp.size_px.y));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m.cg_colour.get());
  glUniform1i(m.u.composite_cg, 0);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  m.DrawCgRows(scene, T_camera_table);
  glDisable(GL_BLEND);

  // 4. The debug overlay, only while a layer or the panel is on or a calibration guide is given.
  m.last_T_camera_table.reset();
  if (Finite(scene.T_camera_table)) m.last_T_camera_table = scene.T_camera_table;
  m.overlay_drawn = AnyOn(m.toggles) || scene.overlay.guide;
  if (m.overlay_drawn) {
    const auto now = std::chrono::steady_clock::now();
    OverlayInput input{.cursor_px = m.cursor_px};
    for (size_t b = 0; b < input.buttons.size(); ++b)
      input.buttons[b] = m.buttons_down[b] || m.buttons_pressed[b];
    m.buttons_pressed = {};
    if (m.overlay_time != std::chrono::steady_clock::time_point{})
      input.dt_s = std::chrono::duration<double>(now - m.overlay_time).count();
    m.overlay_time = now;
    m.overlay->Draw(scene, input, m.toggles, m.output_fbo.get());
  }

  if (m.presentation == Presentation::kVisible) m.Present();
  assert(glGetError() == GL_NO_ERROR);
  stats.cpu_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

void KobitoWindow::ReadBack(ColorImage& out) const {
  const Impl& m = *impl_;
  glfwMakeContextCurrent(m.window);
  out.width_px = m.camera.width_px;
  out.height_px = m.camera.height_px;
  out.bgr.resize(size_t(out.width_px) * out.height_px * 3);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.output_fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, out.width_px, out.height_px, GL_BGR, GL_UNSIGNED_BYTE, out.bgr.data());
}

void KobitoWindow::ReadBackScreen(ColorImage& out) {
  Impl& m = *impl_;
  glfwMakeContextCurrent(m.window);
  const glm::ivec2 size = m.FramebufferSize();
  if (size != m.screen_size_px && size.x > 0 && size.y > 0) {
    m.screen_colour = MakeTarget(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, size, GL_NEAREST);
    m.screen_fbo = gl::MakeFramebuffer();
    glBindFramebuffer(GL_FRAMEBUFFER, m.screen_fbo.get());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                           m.screen_colour.get(), 0);
    m.screen_size_px = size;
  }
  out.width_px = m.screen_size_px.x;
  out.height_px = m.screen_size_px.y;
  out.bgr.resize(size_t(out.width_px) * out.height_px * 3);
  if (out.bgr.empty()) return;
  m.DrawScreen(m.screen_fbo.get(), m.screen_size_px);
  // GL rows count from the bottom; the image's from the top.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.screen_fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, out.width_px, out.height_px, GL_BGR, GL_UNSIGNED_BYTE, out.bgr.data());
  const size_t row = size_t(out.width_px) * 3;
  for (int y = 0; y < out.height_px / 2; ++y)
    std::swap_ranges(out.bgr.begin() + std::ptrdiff_t(row * y),
                     out.bgr.begin() + std::ptrdiff_t(row * (y + 1)),
                     out.bgr.begin() + std::ptrdiff_t(row * (out.height_px - 1 - y)));
}

Result<void> KobitoWindow::SaveScreenshot(const std::filesystem::path& png_file) const {
  ColorImage image;
  ReadBack(image);
  return tracking::SavePng(png_file, image.width_px, image.height_px, 3, image.bgr);
}

bool KobitoWindow::PollEvents() {
  glfwPollEvents();
  impl_->UpdatePointer();
  return glfwWindowShouldClose(impl_->window);
}

void KobitoWindow::SetOverlay(const OverlayToggles& toggles) { impl_->toggles = toggles; }
OverlayToggles KobitoWindow::Overlay() const { return impl_->toggles; }
void KobitoWindow::SetCollisionShapes(const CharacterDef& character) {
  impl_->overlay->SetShapes(character);
}

std::optional<glm::dvec3> KobitoWindow::PointerOnTable() const { return impl_->pointer_on_table; }
bool KobitoWindow::PointerHeld() const { return impl_->held; }

}  // namespace kobito::window
