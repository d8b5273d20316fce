// The Kobito Window's GPU resources: shader programs, the joint meshes and the can's cube,
// the shadow catcher, the lens warp grid and the render targets; the background upload.
#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "shaders.hpp"
#include "window_impl.hpp"

namespace kobito::window {
namespace {

// An indexed vertex array of interleaved float attributes 0 and 1, `components` each (position,
// then normal or texture coordinate).
void UploadIndexed(gl::VertexArray& vao, gl::Buffer& vbo, gl::Buffer& ibo,
                   const std::vector<float>& vertices, const std::vector<uint32_t>& indices,
                   int components) {
  vao = gl::MakeVertexArray();
  vbo = gl::MakeBuffer();
  ibo = gl::MakeBuffer();
  glBindVertexArray(vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
               vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
               indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = 2 * components * sizeof(float);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, components, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, components, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(components * sizeof(float)));
}

}  // namespace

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

  UploadIndexed(mesh_vao, mesh_vbo, mesh_ibo, vertices, indices, 3);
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
  UploadIndexed(warp_vao, warp_vbo, warp_ibo, vertices, indices, 2);
}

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

}  // namespace kobito::window
