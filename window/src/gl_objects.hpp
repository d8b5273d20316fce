// Owning handles of GL objects and the shader-program builder of the Kobito Window. Internal to
// window/src: GL types stay out of the public header.
#pragma once

#include <epoxy/gl.h>

#include <string_view>
#include <utility>

#include "kobito/config/error.hpp"

namespace kobito::window::gl {

// A GL name with its delete function; move-only.
template <void (*Delete)(GLuint)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  ~Handle() {
    if (id_ != 0) Delete(id_);
  }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Handle& operator=(Handle&& o) noexcept {
    std::swap(id_, o.id_);
    return *this;
  }
  GLuint get() const { return id_; }

 private:
  GLuint id_ = 0;
};

void DeleteTexture(GLuint id);
void DeleteFramebuffer(GLuint id);
void DeleteBuffer(GLuint id);
void DeleteVertexArray(GLuint id);
void DeleteProgram(GLuint id);

using Texture = Handle<DeleteTexture>;
using Framebuffer = Handle<DeleteFramebuffer>;
using Buffer = Handle<DeleteBuffer>;
using VertexArray = Handle<DeleteVertexArray>;
using Program = Handle<DeleteProgram>;

Texture MakeTexture();
Framebuffer MakeFramebuffer();
Buffer MakeBuffer();
VertexArray MakeVertexArray();

// Compiles and links a vertex + fragment program; the error carries `name` and GL's log.
Result<Program> BuildProgram(std::string_view name, std::string_view vertex_src,
                             std::string_view fragment_src);

// Fails naming `what` unless the bound draw framebuffer is complete.
Result<void> CheckFramebuffer(std::string_view what);

}  // namespace kobito::window::gl
