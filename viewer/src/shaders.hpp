// GLSL 3.30 core sources of the renderer's three programs.
#pragma once

namespace fog::viewer::shaders {

inline constexpr const char* kPointVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 color;
uniform mat4 mvp;
uniform mat4 model_view;
uniform float point_size;
uniform int attenuate;
uniform float reference_depth;
uniform float max_size;
out vec4 v_color;
void main() {
  gl_Position = mvp * vec4(position, 1.0);
  float size = point_size;
  if (attenuate == 1) {
    float depth = max(-(model_view * vec4(position, 1.0)).z, 1e-3);
    size = clamp(point_size * reference_depth / depth, 1.0, max_size);
  }
  gl_PointSize = size;
  v_color = color;
}
)";

inline constexpr const char* kPointFragment = R"(#version 330 core
in vec4 v_color;
uniform int round_points;
uniform float intensity;
out vec4 frag_color;
void main() {
  if (round_points == 1) {
    vec2 d = gl_PointCoord * 2.0 - 1.0;
    if (dot(d, d) > 1.0) discard;
  }
  frag_color = vec4(v_color.rgb * intensity, 1.0);
}
)";

inline constexpr const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 color;
layout(location = 2) in vec3 normal;
layout(location = 3) in vec2 uv;
uniform mat4 mvp;
uniform mat3 normal_to_screen;
out vec4 v_color;
out vec3 v_normal;
out vec2 v_uv;
void main() {
  gl_Position = mvp * vec4(position, 1.0);
  v_color = color;
  v_normal = normal_to_screen * normal;
  v_uv = uv;
}
)";

inline constexpr const char* kMeshFragment = R"(#version 330 core
in vec4 v_color;
in vec3 v_normal;
in vec2 v_uv;
uniform vec4 base_color;
uniform int has_texture;
uniform int lit;
uniform vec3 light_dir;
uniform float intensity;
uniform sampler2D albedo;
out vec4 frag_color;
void main() {
  vec4 c = v_color * base_color;
  if (has_texture == 1) c *= texture(albedo, v_uv);
  if (lit == 1) {
    float n_len = length(v_normal);
    float diffuse = n_len > 0.0 ? abs(dot(v_normal / n_len, light_dir)) : 1.0;
    c.rgb *= 0.35 + 0.65 * diffuse;
  }
  frag_color = vec4(c.rgb * intensity, 1.0);
}
)";

// A full-screen triangle that looks up, per output pixel, where it comes from in the view image:
// inverse corner-pin homography, then the horizontal mirror.
inline constexpr const char* kComposeVertex = R"(#version 330 core
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

inline constexpr const char* kComposeFragment = R"(#version 330 core
uniform sampler2D view_image;
uniform mat3 inverse_homography;
uniform int warp;
uniform int mirror_x;
uniform vec2 output_size;
uniform vec4 viewport;
out vec4 frag_color;
void main() {
  vec2 local = gl_FragCoord.xy - viewport.xy;
  vec2 q = vec2(local.x, viewport.w - local.y) * output_size / viewport.zw;
  vec2 m = q;
  if (warp == 1) {
    vec3 h = inverse_homography * vec3(q, 1.0);
    if (h.z <= 0.0) { frag_color = vec4(0.0, 0.0, 0.0, 1.0); return; }
    m = h.xy / h.z;
  }
  if (m.x < 0.0 || m.y < 0.0 || m.x > output_size.x || m.y > output_size.y) {
    frag_color = vec4(0.0, 0.0, 0.0, 1.0);
    return;
  }
  if (mirror_x == 1) m.x = output_size.x - m.x;
  frag_color = vec4(texture(view_image, vec2(m.x / output_size.x, 1.0 - m.y / output_size.y)).rgb, 1.0);
}
)";

// An RGBA image (HUD text, labels) drawn over a window's framebuffer inside a viewport, 1:1 and
// alpha-blended; the same full-screen triangle as the compose pass.
inline constexpr const char* kOverlayFragment = R"(#version 330 core
uniform sampler2D overlay_image;
uniform vec4 viewport;
out vec4 frag_color;
void main() {
  vec2 local = (gl_FragCoord.xy - viewport.xy) / viewport.zw;
  frag_color = texture(overlay_image, vec2(local.x, 1.0 - local.y));
}
)";

}  // namespace fog::viewer::shaders
