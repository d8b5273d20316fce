#include "kobito/window/window.hpp"

// epoxy before GLFW, which must not include GL headers itself.
#include "gl_objects.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "lens_warp.hpp"
#include "overlay.hpp"
#include "pointer.hpp"
#include "shaders.hpp"

namespace kobito::runtime {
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

constexpr std::array<glm::dvec3, 8> kUnitCube = {glm::dvec3(-0.5, -0.5, -0.5),
                                                 {0.5, -0.5, -0.5},
                                                 {-0.5, 0.5, -0.5},
                                                 {0.5, 0.5, -0.5},
                                                 {-0.5, -0.5, 0.5},
                                                 {0.5, -0.5, 0.5},
                                                 {-0.5, 0.5, 0.5},
                                                 {0.5, 0.5, 0.5}};

struct IndexRange {
  GLsizei count = 0;
  size_t first_byte = 0;
};

}  // namespace

struct KobitoWindow::Impl {
  GLFWwindow* window = nullptr;
  Presentation presentation = Presentation::kHidden;
  WindowSettings settings;
  CameraModel camera;
  animation::Skeleton skeleton;
  LensWarp warp;
  glm::dmat4 light_clip_from_table{1.0};  // the light's view-projection
  glm::dmat4 shadow_from_table{1.0};      // the same to shadow-map coordinates, [0, 1]^3
  glm::dmat4 projection{1.0};
  double kernel_uv = 0;

  gl::Program depth, kobito, catcher, composite, present;
  struct {
    GLint depth_clip, kobito_clip, kobito_normal, kobito_colour, kobito_light, kobito_ambient;
    GLint catcher_clip, catcher_shadow, catcher_map, catcher_kernel, catcher_darkness, catcher_bias;
    GLint composite_output, composite_buffer, composite_cg;
    GLint present_uv, present_height, present_image;
  } u{};

  gl::VertexArray mesh_vao, catcher_vao, warp_vao, present_vao;
  gl::Buffer mesh_vbo, mesh_ibo, catcher_vbo, warp_vbo, warp_ibo;
  std::vector<IndexRange> joint_ranges;  // per joint; count 0: no geometry
  IndexRange cube;                       // unit cube for the can
  std::vector<glm::dvec2> band_rows_px;  // per row of grid cells: its CG-buffer y range

  gl::Texture shadow_map, cg_colour, cg_depth, output_colour;
  gl::Framebuffer shadow_fbo, cg_fbo, output_fbo;
  gl::Texture screen_colour;  // ReadBackScreen's off-screen framebuffer, made on first use
  gl::Framebuffer screen_fbo;
  glm::ivec2 screen_size_px{0};
  std::vector<std::uint8_t> background_bgra;  // scratch: the frame as B, G, R, A

  std::vector<glm::dmat4> T_body_joint;  // scratch, joint count
  glm::dvec2 table_half_m{0.0};
  std::array<glm::dvec3, 8> kobito_box{};   // corners of a box around any pose, body frame
  std::vector<glm::vec3> catcher_vertices;  // scratch: shadow footprints, 6 vertices each
  double head_m = 0;                        // top of the rest pose above the feet

  std::unique_ptr<DebugOverlay> overlay;
  OverlayToggles toggles;
  bool overlay_drawn = false;  // the last Draw drew the overlay
  std::chrono::steady_clock::time_point overlay_time{};
  // The pointer, updated by the callbacks and PollEvents; buttons: left, right, middle.
  std::array<bool, 3> buttons_down{}, buttons_pressed{};  // pressed: since the last overlay frame
  bool held = false;
  std::optional<glm::dvec2> cursor_px;
  std::optional<Pose> last_T_camera_table;
  std::optional<glm::dvec3> pointer_on_table;

  ~Impl() {
    // GL objects go before their context.
    if (window) glfwMakeContextCurrent(window);
    overlay.reset();
    depth = {}, kobito = {}, catcher = {}, composite = {}, present = {};
    mesh_vao = {}, catcher_vao = {}, warp_vao = {}, present_vao = {};
    mesh_vbo = {}, mesh_ibo = {}, catcher_vbo = {}, warp_vbo = {}, warp_ibo = {};
    shadow_map = {}, cg_colour = {}, cg_depth = {}, output_colour = {};
    shadow_fbo = {}, cg_fbo = {}, output_fbo = {}, screen_colour = {}, screen_fbo = {};
    if (window) glfwDestroyWindow(window);
  }

  Result<void> BuildPrograms();
  void UploadMeshes(const animation::Model& model);
  void UploadCatcher(const animation::Model& model, glm::dvec2 table_size_m);
  void AddFootprint(const glm::dmat4& T_table_object, std::span<const glm::dvec3, 8> box);
  void UploadWarp();
  void DrawCgRows(const SceneView& scene, const glm::dmat4& T_camera_table);
  Result<void> MakeTargets();
  void FitShadow(glm::dvec2 table_size_m);
  void UploadBackground(const FrameView& frame);
  template <class DrawJoint>
  void ForEachJoint(const SceneView& scene, DrawJoint&& draw_joint);
  glm::ivec2 FramebufferSize() const;
  void DrawScreen(GLuint framebuffer, glm::ivec2 size_px);
  void Present();
  std::optional<glm::dvec2> CursorPixel() const;
  void UpdatePointer();
  static void OnKey(GLFWwindow* window, int key, int scancode, int action, int mods);
  static void OnMouseButton(GLFWwindow* window, int button, int action, int mods);
};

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

Result<void> KobitoWindow::Impl::BuildPrograms() {
  auto d = gl::BuildProgram("depth", shaders::kDepthVertex, shaders::kDepthFragment);
  if (!d) return std::unexpected(d.error());
  auto k = gl::BuildProgram("kobito", shaders::kKobitoVertex, shaders::kKobitoFragment);
  if (!k) return std::unexpected(k.error());
  auto c = gl::BuildProgram("catcher", shaders::kCatcherVertex, shaders::kCatcherFragment);
  if (!c) return std::unexpected(c.error());
  auto m = gl::BuildProgram("composite", shaders::kCompositeVertex, shaders::kCompositeFragment);
  if (!m) return std::unexpected(m.error());
  auto p = gl::BuildProgram("present", shaders::kPresentVertex, shaders::kPresentFragment);
  if (!p) return std::unexpected(p.error());
  depth = std::move(*d), kobito = std::move(*k), catcher = std::move(*c), composite = std::move(*m);
  present = std::move(*p);
  present_vao = gl::MakeVertexArray();
  u.depth_clip = glGetUniformLocation(depth.get(), "u_clip_from_object");
  u.kobito_clip = glGetUniformLocation(kobito.get(), "u_clip_from_object");
  u.kobito_normal = glGetUniformLocation(kobito.get(), "u_camera_from_object");
  u.kobito_colour = glGetUniformLocation(kobito.get(), "u_colour");
  u.kobito_light = glGetUniformLocation(kobito.get(), "u_light_camera");
  u.kobito_ambient = glGetUniformLocation(kobito.get(), "u_ambient");
  u.catcher_clip = glGetUniformLocation(catcher.get(), "u_clip_from_table");
  u.catcher_shadow = glGetUniformLocation(catcher.get(), "u_shadow_from_table");
  u.catcher_map = glGetUniformLocation(catcher.get(), "u_shadow_map");
  u.catcher_kernel = glGetUniformLocation(catcher.get(), "u_kernel_uv");
  u.catcher_darkness = glGetUniformLocation(catcher.get(), "u_darkness");
  u.catcher_bias = glGetUniformLocation(catcher.get(), "u_bias");
  u.composite_output = glGetUniformLocation(composite.get(), "u_output_size");
  u.composite_buffer = glGetUniformLocation(composite.get(), "u_buffer_size");
  u.composite_cg = glGetUniformLocation(composite.get(), "u_cg");
  u.present_uv = glGetUniformLocation(present.get(), "u_uv_from_screen");
  u.present_height = glGetUniformLocation(present.get(), "u_screen_height");
  u.present_image = glGetUniformLocation(present.get(), "u_image");
  return {};
}

// All joint meshes and the can's unit cube in one vertex and one index buffer.
void KobitoWindow::Impl::UploadMeshes(const animation::Model& model) {
  std::vector<float> vertices;  // x, y, z, nx, ny, nz
  std::vector<uint32_t> indices;
  auto add = [&](const std::vector<glm::dvec3>& p, const std::vector<glm::dvec3>& n,
                 const std::vector<uint32_t>& idx) {
    const auto base = static_cast<uint32_t>(vertices.size() / 6);
    for (size_t i = 0; i < p.size(); ++i) {
      for (double v : {p[i].x, p[i].y, p[i].z, n[i].x, n[i].y, n[i].z})
        vertices.push_back(static_cast<float>(v));
    }
    IndexRange range{static_cast<GLsizei>(idx.size()), indices.size() * sizeof(uint32_t)};
    for (uint32_t i : idx) indices.push_back(base + i);
    return range;
  };
  for (const animation::JointMesh& mesh : model.meshes)
    joint_ranges.push_back(add(mesh.positions_m, mesh.normals, mesh.indices));

  const std::vector<glm::dvec3> corners(kUnitCube.begin(), kUnitCube.end());
  const std::vector<uint32_t> cube_idx = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                                          2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  cube = add(corners, std::vector<glm::dvec3>(8, glm::dvec3(0, 1, 0)), cube_idx);

  mesh_vao = gl::MakeVertexArray();
  mesh_vbo = gl::MakeBuffer();
  mesh_ibo = gl::MakeBuffer();
  glBindVertexArray(mesh_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
               vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_ibo.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
               indices.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<void*>(3 * sizeof(float)));
}

// The catcher is drawn only where a shadow can fall: per caster, the table rectangle holding the
// shadow of a box around it (the penumbra included), so the costly PCF runs on a few per cent of
// the table. A Kobito's box is its rest pose grown by 3 cm: poses stay inside the rigid body.
void KobitoWindow::Impl::UploadCatcher(const animation::Model& model, glm::dvec2 table) {
  table_half_m = table / 2.0;
  const animation::Pose rest = animation::RestPose(model.skeleton);
  animation::BodyTransforms(model.skeleton, rest, T_body_joint);
  glm::dvec3 lo(1e30), hi(-1e30);
  for (size_t j = 0; j < model.meshes.size(); ++j) {
    for (const glm::dvec3& v : model.meshes[j].positions_m) {
      const glm::dvec3 p(T_body_joint[j] * glm::dvec4(v, 1.0));
      lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
  }
  head_m = hi.y;
  lo -= 0.03, hi += 0.03;
  for (int i = 0; i < 8; ++i)
    kobito_box[i] = {i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z};
  catcher_vao = gl::MakeVertexArray();
  catcher_vbo = gl::MakeBuffer();
  glBindVertexArray(catcher_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, catcher_vbo.get());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
}

void KobitoWindow::Impl::AddFootprint(const glm::dmat4& T_table_object,
                                      std::span<const glm::dvec3, 8> box) {
  const glm::dvec3 d = settings.light_dir;
  glm::dvec2 lo(1e30), hi(-1e30);
  for (const glm::dvec3& corner : box) {
    const glm::dvec3 p(T_table_object * glm::dvec4(corner, 1.0));
    const glm::dvec3 on_table = p - d * (p.y / d.y);  // along the light onto y = 0
    lo = glm::min(lo, glm::dvec2(on_table.x, on_table.z)),
    hi = glm::max(hi, glm::dvec2(on_table.x, on_table.z));
  }
  lo = glm::max(lo - settings.softness_m, -table_half_m),
  hi = glm::min(hi + settings.softness_m, table_half_m);
  if (!(lo.x < hi.x && lo.y < hi.y)) return;  // off the table
  const auto x0 = static_cast<float>(lo.x), x1 = static_cast<float>(hi.x);
  const auto z0 = static_cast<float>(lo.y), z1 = static_cast<float>(hi.y);
  for (const glm::vec3& v : {glm::vec3(x0, 0, z0), glm::vec3(x1, 0, z0), glm::vec3(x1, 0, z1),
                             glm::vec3(x0, 0, z0), glm::vec3(x1, 0, z1), glm::vec3(x0, 0, z1)})
    catcher_vertices.push_back(v);
}

void KobitoWindow::Impl::UploadWarp() {
  std::vector<float> vertices;
  for (size_t k = 0; k < warp.output_px.size(); ++k) {
    for (float v :
         {warp.output_px[k].x, warp.output_px[k].y, warp.buffer_px[k].x, warp.buffer_px[k].y})
      vertices.push_back(v);
  }
  std::vector<uint32_t> indices;
  for (int j = 0; j + 1 < warp.rows; ++j) {
    for (int i = 0; i + 1 < warp.columns; ++i) {
      const auto a = static_cast<uint32_t>(j * warp.columns + i), b = a + 1;
      const auto c = a + static_cast<uint32_t>(warp.columns), d = c + 1;
      for (uint32_t v : {a, b, d, a, d, c}) indices.push_back(v);
    }
  }
  for (int j = 0; j + 1 < warp.rows; ++j) {
    glm::dvec2 range(1e30, -1e30);
    for (int i = 0; i < 2 * warp.columns; ++i) {
      const double y = warp.buffer_px[size_t(j * warp.columns + i)].y;
      range = {std::min(range.x, y), std::max(range.y, y)};
    }
    band_rows_px.push_back(range);
  }
  warp_vao = gl::MakeVertexArray();
  warp_vbo = gl::MakeBuffer();
  warp_ibo = gl::MakeBuffer();
  glBindVertexArray(warp_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, warp_vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
               vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, warp_ibo.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
               indices.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                        reinterpret_cast<void*>(2 * sizeof(float)));
}

namespace {

gl::Texture MakeTarget(GLenum internal, GLenum format, GLenum type, glm::ivec2 size, GLint filter) {
  gl::Texture t = gl::MakeTexture();
  glBindTexture(GL_TEXTURE_2D, t.get());
  glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal), size.x, size.y, 0, format, type,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

}  // namespace

Result<void> KobitoWindow::Impl::MakeTargets() {
  const glm::ivec2 map(settings.map_px);
  shadow_map =
      MakeTarget(GL_DEPTH_COMPONENT24, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, map, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  // Outside the map: lit.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  const std::array<float, 4> far_border = {1, 1, 1, 1};
  glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, far_border.data());
  shadow_fbo = gl::MakeFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_map.get(), 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  if (auto ok = gl::CheckFramebuffer("shadow map"); !ok) return ok;

  cg_colour = MakeTarget(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, warp.size_px, GL_LINEAR);
  cg_depth = MakeTarget(GL_DEPTH24_STENCIL8, GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8, warp.size_px,
                        GL_NEAREST);
  cg_fbo = gl::MakeFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, cg_fbo.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, cg_colour.get(), 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_TEXTURE_2D, cg_depth.get(),
                         0);
  if (auto ok = gl::CheckFramebuffer("CG buffer"); !ok) return ok;

  const glm::ivec2 out(camera.width_px, camera.height_px);
  output_colour = MakeTarget(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, out, GL_LINEAR);
  output_fbo = gl::MakeFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, output_fbo.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, output_colour.get(),
                         0);
  if (auto ok = gl::CheckFramebuffer("output image"); !ok) return ok;
  background_bgra.resize(size_t(out.x) * out.y * 4);
  return {};
}

// An orthographic light view holding the table top and everything up to 0.5 m above it.
void KobitoWindow::Impl::FitShadow(glm::dvec2 table) {
  const glm::dvec3 d = settings.light_dir;
  const glm::dvec3 up = std::abs(d.z) < 0.99 ? glm::dvec3(0, 0, -1) : glm::dvec3(1, 0, 0);
  const glm::dmat4 view = glm::lookAt(d, glm::dvec3(0.0), up);
  glm::dvec3 lo(1e30), hi(-1e30);
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 corner((i & 1 ? 0.5 : -0.5) * table.x, i & 2 ? 0.5 : -0.01,
                            (i & 4 ? 0.5 : -0.5) * table.y);
    const glm::dvec3 v(view * glm::dvec4(corner, 1.0));
    lo = glm::min(lo, v), hi = glm::max(hi, v);
  }
  const glm::dmat4 ortho = glm::ortho(lo.x, hi.x, lo.y, hi.y, -hi.z - 0.01, -lo.z + 0.01);
  const glm::dmat4 to_unit = glm::translate(glm::dmat4(1.0), glm::dvec3(0.5)) *
                             glm::scale(glm::dmat4(1.0), glm::dvec3(0.5));
  light_clip_from_table = ortho * view;
  shadow_from_table = to_unit * light_clip_from_table;
  kernel_uv = settings.softness_m / std::max(hi.x - lo.x, hi.y - lo.y);
}

// The frame goes straight into the output image, which the composite then blends the CG over.
void KobitoWindow::Impl::UploadBackground(const FrameView& frame) {
  const size_t n = size_t(frame.width_px) * frame.height_px;
  const std::uint8_t* in = frame.pixels.data();
  std::uint8_t* out = background_bgra.data();
  if (frame.channels == 1) {
    for (size_t i = 0; i < n; ++i, out += 4) out[0] = out[1] = out[2] = in[i], out[3] = 255;
  } else {
    for (size_t i = 0; i < n; ++i, out += 4, in += 3)
      out[0] = in[0], out[1] = in[1], out[2] = in[2], out[3] = 255;
  }
  glBindTexture(GL_TEXTURE_2D, output_colour.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, frame.width_px, frame.height_px, GL_BGRA,
                  GL_UNSIGNED_BYTE, background_bgra.data());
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
      Matrix(scene.T_table_can) * glm::scale(glm::dmat4(1.0), glm::dvec3(scene.can_edge_m));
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

}  // namespace kobito::runtime
