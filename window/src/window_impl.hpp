// The Kobito Window's private state, shared by window.cpp (the window, Draw) and
// gpu_resources.cpp (the programs, buffers and render targets it uploads once).
#pragma once

// epoxy before GLFW, which must not include GL headers itself.
#include "gl_objects.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <array>
#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "kobito/window/window.hpp"
#include "lens_warp.hpp"
#include "overlay.hpp"

namespace kobito::window {

inline constexpr std::array<glm::dvec3, 8> kUnitCube = {glm::dvec3(-0.5, -0.5, -0.5),
                                                        {0.5, -0.5, -0.5},
                                                        {-0.5, 0.5, -0.5},
                                                        {0.5, 0.5, -0.5},
                                                        {-0.5, -0.5, 0.5},
                                                        {0.5, -0.5, 0.5},
                                                        {-0.5, 0.5, 0.5},
                                                        {0.5, 0.5, 0.5}};

// A render target texture of `size`, clamped at its edges.
gl::Texture MakeTarget(GLenum internal, GLenum format, GLenum type, glm::ivec2 size, GLint filter);

struct IndexRange {
  GLsizei count = 0;
  size_t first_byte = 0;
};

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

}  // namespace kobito::window
