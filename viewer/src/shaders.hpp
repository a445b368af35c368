// GLSL sources of the renderer's programs: OpenGL 3.3 core, and 4.3 for late re-projection's compute passes.
#pragma once

#include <string>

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

// Late re-projection, first pass: one point per pixel of a finished view. The pixel's centre and
// its depth give its point in P0's normalised device coordinates; `reproject` (P1's view-projection
// times the inverse of P0's) takes it to P1's clip space. Points behind P1's eye are clipped; the
// background (depth 1) is re-projected too, so only true holes are left uncovered.
inline constexpr const char* kReprojectVertex = R"(#version 330 core
uniform sampler2D src_color;
uniform sampler2D src_depth;
uniform ivec2 size;
uniform mat4 reproject;
out vec4 v_color;
void main() {
  ivec2 px = ivec2(gl_VertexID % size.x, gl_VertexID / size.x);
  float d = texelFetch(src_depth, px, 0).r;
  vec3 ndc = vec3((vec2(px) + 0.5) / vec2(size) * 2.0 - 1.0, d * 2.0 - 1.0);
  gl_Position = reproject * vec4(ndc, 1.0);
  // What P0 showed at (or near) its far plane must not be clipped by P1's planes, fitted a little
  // nearer: held just inside P1's far plane, it stays behind everything else.
  gl_Position.z = min(gl_Position.z, gl_Position.w * 0.999999);
  gl_PointSize = 1.0;
  v_color = vec4(texelFetch(src_color, px, 0).rgb, 1.0);
}
)";

inline constexpr const char* kReprojectFragment = R"(#version 330 core
in vec4 v_color;
out vec4 frag_color;
void main() { frag_color = v_color; }
)";

// The same first pass as a compute shader (OpenGL 4.3), run twice over the view's pixels: `pass` 0
// keeps each target pixel's nearest re-projected depth (an atomic minimum over the depth's bits:
// non-negative floats order like their bit patterns), `pass` 1 writes the colour of the pixel
// that won. No point primitives: on a software rasteriser the point pipeline's per-primitive cost
// is most of the first pass's time.
inline constexpr const char* kReprojectSplatCompute = R"(#version 430 core
layout(local_size_x = 8, local_size_y = 8) in;
uniform sampler2D src_color;
uniform sampler2D src_depth;
uniform mat4 reproject;
uniform int pass;
layout(r32ui, binding = 0) uniform uimage2D splat_depth;
layout(rgba8, binding = 1) uniform writeonly image2D splat_color;
void main() {
  ivec2 size = textureSize(src_depth, 0);
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= size.x || px.y >= size.y) return;
  float d = texelFetch(src_depth, px, 0).r;
  vec3 ndc = vec3((vec2(px) + 0.5) / vec2(size) * 2.0 - 1.0, d * 2.0 - 1.0);
  vec4 c = reproject * vec4(ndc, 1.0);
  if (c.w <= 0.0) return;
  c.z = min(c.z, c.w * 0.999999);  // as the point pass: P0's far plane stays in
  vec3 q = c.xyz / c.w;
  if (q.x < -1.0 || q.x >= 1.0 || q.y < -1.0 || q.y >= 1.0 || q.z < -1.0) return;
  ivec2 target = min(ivec2(floor((q.xy * 0.5 + 0.5) * vec2(size))), size - 1);
  uint key = floatBitsToUint(q.z * 0.5 + 0.5);
  if (pass == 0) {
    imageAtomicMin(splat_depth, target, key);
  } else if (imageLoad(splat_depth, target).r == key) {
    imageStore(splat_color, target, vec4(texelFetch(src_color, px, 0).rgb, 1.0));
  }
}
)";

// Last pass: pixels no point landed on (alpha 0: disocclusions, cracks where the surface grew, the
// border P0 did not see) take the farthest of the nearest ring of covered neighbours, so what was
// hidden is filled with what lies behind, not with the occluder; holes wider than `radius` take
// the background colour. One body (kFillColour) for both paths: a full-screen fragment pass reading
// the point pass's depth (OpenGL 3.3), and a compute pass reading the compute splat's depth bits,
// which llvmpipe runs at a fraction of the fragment pass's cost. Each source declares
// splat_depth_at() before the body.
inline constexpr const char* kFillColour = R"(
uniform sampler2D splat_color;
uniform vec3 background;
uniform int radius;
vec3 fill_colour(ivec2 px, ivec2 size) {
  vec4 c = texelFetch(splat_color, px, 0);
  if (c.a > 0.5) return c.rgb;
  for (int r = 1; r <= radius; ++r) {
    float best = -1.0;
    vec3 best_color = vec3(0.0);
    // The ring's 8r pixels, side by side (no loop over the square inside it).
    for (int side = 0; side < 4; ++side) {
      for (int j = 0; j < 2 * r; ++j) {
        ivec2 o = side == 0 ? ivec2(-r + j, -r) : side == 1 ? ivec2(r, -r + j) : side == 2 ? ivec2(r - j, r) : ivec2(-r, r - j);
        ivec2 q = px + o;
        if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) continue;
        vec4 s = texelFetch(splat_color, q, 0);
        if (s.a < 0.5) continue;
        float d = splat_depth_at(q);
        if (d > best) { best = d; best_color = s.rgb; }
      }
    }
    if (best >= 0.0) return best_color;
  }
  return background;
}
)";

inline std::string fill_fragment_source() {
  return std::string(R"(#version 330 core
uniform sampler2D splat_depth;
float splat_depth_at(ivec2 q) { return texelFetch(splat_depth, q, 0).r; }
)") + kFillColour +
         R"(
out vec4 frag_color;
void main() { frag_color = vec4(fill_colour(ivec2(gl_FragCoord.xy), textureSize(splat_color, 0)), 1.0); }
)";
}

inline std::string fill_compute_source() {
  return std::string(R"(#version 430 core
layout(local_size_x = 8, local_size_y = 8) in;
uniform usampler2D splat_depth;
float splat_depth_at(ivec2 q) { return uintBitsToFloat(texelFetch(splat_depth, q, 0).r); }
)") + kFillColour +
         R"(
layout(rgba8, binding = 0) uniform writeonly image2D view_color;
void main() {
  ivec2 size = textureSize(splat_color, 0);
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= size.x || px.y >= size.y) return;
  imageStore(view_color, px, vec4(fill_colour(px, size), 1.0));
}
)";
}

}  // namespace fog::viewer::shaders
