// GLSL 3.30 core sources of the Kobito Window's passes (docs/kobito-window.md).
#pragma once

#include <string_view>

namespace kobito::window::shaders {

// Positions only: the shadow map and the can's depth-only proxy.
inline constexpr std::string_view kDepthVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_clip_from_object;
void main() { gl_Position = u_clip_from_object * vec4(a_pos, 1.0); }
)";
inline constexpr std::string_view kDepthFragment = R"(#version 330 core
void main() {}
)";

// A Kobito joint mesh, Lambert-lit in one colour; premultiplied, opaque.
inline constexpr std::string_view kKobitoVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_clip_from_object;
uniform mat3 u_camera_from_object;  // rotation
out vec3 v_normal_camera;
void main() {
  v_normal_camera = u_camera_from_object * a_normal;
  gl_Position = u_clip_from_object * vec4(a_pos, 1.0);
}
)";
inline constexpr std::string_view kKobitoFragment = R"(#version 330 core
in vec3 v_normal_camera;
uniform vec3 u_colour;
uniform vec3 u_light_camera;  // unit, towards the light
uniform float u_ambient;
out vec4 o_colour;
void main() {
  float lambert = max(dot(normalize(v_normal_camera), u_light_camera), 0.0);
  o_colour = vec4(u_colour * (u_ambient + (1.0 - u_ambient) * lambert), 1.0);
}
)";

// The shadow catcher: the table top, transparent black with alpha = darkness x occlusion, so
// blending (ONE, ONE_MINUS_SRC_ALPHA) multiplies the background by 1 - alpha. Soft edges from a
// 4x4 grid of hardware-filtered (2x2 PCF) shadow-map taps over the penumbra radius.
inline constexpr std::string_view kCatcherVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos_table;
uniform mat4 u_clip_from_table;
uniform mat4 u_shadow_from_table;  // to shadow-map [0, 1]^3
out vec3 v_shadow;
void main() {
  v_shadow = (u_shadow_from_table * vec4(a_pos_table, 1.0)).xyz;
  gl_Position = u_clip_from_table * vec4(a_pos_table, 1.0);
}
)";
inline constexpr std::string_view kCatcherFragment = R"(#version 330 core
in vec3 v_shadow;
uniform sampler2DShadow u_shadow_map;
uniform vec2 u_kernel_uv;  // penumbra radius in shadow-map uv
uniform float u_darkness;
uniform float u_bias;      // shadow-map depth units
out vec4 o_colour;
void main() {
  float lit = 0.0;
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      vec2 offset = (vec2(i, j) - 1.5) / 1.5 * u_kernel_uv;
      lit += texture(u_shadow_map, vec3(v_shadow.xy + offset, v_shadow.z - u_bias));
    }
  }
  o_colour = vec4(0.0, 0.0, 0.0, u_darkness * (1.0 - lit / 16.0));
}
)";

// The composite through the lens warp grid: the CG (premultiplied), blended (ONE,
// ONE_MINUS_SRC_ALPHA) over the camera frame already in the output image.
inline constexpr std::string_view kCompositeVertex = R"(#version 330 core
layout(location = 0) in vec2 a_output_px;
layout(location = 1) in vec2 a_buffer_px;
uniform vec2 u_output_size;
uniform vec2 u_buffer_size;
out vec2 v_buffer_uv;
void main() {
  v_buffer_uv = (a_buffer_px + 0.5) / u_buffer_size;
  gl_Position = vec4((a_output_px + 0.5) / u_output_size * 2.0 - 1.0, 0.0, 1.0);
}
)";
inline constexpr std::string_view kCompositeFragment = R"(#version 330 core
in vec2 v_buffer_uv;
uniform sampler2D u_cg;
out vec4 o_colour;
void main() { o_colour = texture(u_cg, v_buffer_uv); }
)";

// The drawn image onto the framebuffer through the display mapping: one triangle covering the
// framebuffer, each fragment looking up its image position (black outside the image).
inline constexpr std::string_view kPresentVertex = R"(#version 330 core
const vec2 k_corners[3] = vec2[3](vec2(-1.0, -1.0), vec2(3.0, -1.0), vec2(-1.0, 3.0));
void main() { gl_Position = vec4(k_corners[gl_VertexID], 0.0, 1.0); }
)";
inline constexpr std::string_view kPresentFragment = R"(#version 330 core
uniform mat3 u_uv_from_screen;  // framebuffer position (y down) to image uv (row 0 at v = 0)
uniform float u_screen_height;
uniform sampler2D u_image;
out vec4 o_colour;
void main() {
  vec3 p = u_uv_from_screen * vec3(gl_FragCoord.x, u_screen_height - gl_FragCoord.y, 1.0);
  vec2 uv = p.xy / p.z;
  bool inside = p.z > 0.0 && all(greaterThanEqual(uv, vec2(0.0))) && all(lessThan(uv, vec2(1.0)));
  o_colour = inside ? vec4(texture(u_image, uv).rgb, 1.0) : vec4(0.0, 0.0, 0.0, 1.0);
}
)";

}  // namespace kobito::window::shaders
