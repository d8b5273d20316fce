#include "gl_objects.hpp"

#include <fmt/format.h>

#include <string>

namespace kobito::window::gl {

void DeleteTexture(GLuint id) { glDeleteTextures(1, &id); }
void DeleteFramebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void DeleteBuffer(GLuint id) { glDeleteBuffers(1, &id); }
void DeleteVertexArray(GLuint id) { glDeleteVertexArrays(1, &id); }
void DeleteProgram(GLuint id) { glDeleteProgram(id); }

Texture MakeTexture() {
  GLuint id = 0;
  glGenTextures(1, &id);
  return Texture(id);
}
Framebuffer MakeFramebuffer() {
  GLuint id = 0;
  glGenFramebuffers(1, &id);
  return Framebuffer(id);
}
Buffer MakeBuffer() {
  GLuint id = 0;
  glGenBuffers(1, &id);
  return Buffer(id);
}
VertexArray MakeVertexArray() {
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  return VertexArray(id);
}

namespace {

std::string InfoLog(GLuint id, bool program) {
  GLint length = 0;
  program ? glGetProgramiv(id, GL_INFO_LOG_LENGTH, &length)
          : glGetShaderiv(id, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
  program ? glGetProgramInfoLog(id, length, nullptr, log.data())
          : glGetShaderInfoLog(id, length, nullptr, log.data());
  return log.c_str();
}

Result<GLuint> Compile(std::string_view name, GLenum stage, std::string_view src) {
  const GLuint shader = glCreateShader(stage);
  const char* text = src.data();
  const GLint length = static_cast<GLint>(src.size());
  glShaderSource(shader, 1, &text, &length);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok) return shader;
  std::string log = InfoLog(shader, false);
  glDeleteShader(shader);
  return Fail(
      fmt::format("shader '{}' ({})", name, stage == GL_VERTEX_SHADER ? "vertex" : "fragment"),
      "does not compile: " + log);
}

}  // namespace

Result<Program> BuildProgram(std::string_view name, std::string_view vertex_src,
                             std::string_view fragment_src) {
  auto vs = Compile(name, GL_VERTEX_SHADER, vertex_src);
  if (!vs) return std::unexpected(vs.error());
  auto fs = Compile(name, GL_FRAGMENT_SHADER, fragment_src);
  if (!fs) {
    glDeleteShader(*vs);
    return std::unexpected(fs.error());
  }
  Program program(glCreateProgram());
  glAttachShader(program.get(), *vs);
  glAttachShader(program.get(), *fs);
  glLinkProgram(program.get());
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = 0;
  glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
  if (!ok)
    return Fail(fmt::format("shader '{}'", name), "does not link: " + InfoLog(program.get(), true));
  return program;
}

Result<void> CheckFramebuffer(std::string_view what) {
  const GLenum status = glCheckFramebufferStatus(GL_DRAW_FRAMEBUFFER);
  if (status == GL_FRAMEBUFFER_COMPLETE) return {};
  return Fail(std::string(what), fmt::format("framebuffer incomplete (GL status 0x{:x})", status));
}

}  // namespace kobito::window::gl
