#include "fog/viewer/renderer.hpp"

#include <algorithm>
#include <initializer_list>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include "fog/core/log.hpp"
#include "fog/viewer/placement_check.hpp"
#include "gl_functions.hpp"
#include "shaders.hpp"

namespace fog::viewer {
namespace {

constexpr int kMaxSlots = 8;
// Holes of late re-projection wider than twice this take the background colour. An eye move of a
// few centimetres opens disocclusions of a few pixels at 1280x800 (docs/rendering.md).
constexpr int kFillRadiusPx = 6;
constexpr GLuint kPosition = 0, kColor = 1, kNormal = 2, kUv = 3;

Eigen::Matrix4f to_float(const Eigen::Matrix4d& m) { return m.cast<float>(); }

class Program {
 public:
  GLuint id = 0;
  std::map<std::string, GLint> uniforms;
  GLint loc(const GlFunctions& gl, const char* name) {
    auto it = uniforms.find(name);
    if (it != uniforms.end()) return it->second;
    return uniforms[name] = gl.GetUniformLocation(id, name);
  }
};

Result<GLuint> compile(const GlFunctions& gl, GLenum type, const char* source, const char* what) {
  GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log_text[2048] = {};
    gl.GetShaderInfoLog(shader, sizeof(log_text), nullptr, log_text);
    gl.DeleteShader(shader);
    return Error(std::string("renderer: ") + what + " shader: " + log_text);
  }
  return shader;
}

// Links the compiled `shaders` into a program (deleting the shaders either way).
Result<Program> link_shaders(const GlFunctions& gl, std::initializer_list<GLuint> shaders, const char* what) {
  Program p;
  p.id = gl.CreateProgram();
  for (GLuint s : shaders) gl.AttachShader(p.id, s);
  gl.LinkProgram(p.id);
  for (GLuint s : shaders) gl.DeleteShader(s);
  GLint ok = 0;
  gl.GetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log_text[2048] = {};
    gl.GetProgramInfoLog(p.id, sizeof(log_text), nullptr, log_text);
    gl.DeleteProgram(p.id);
    return Error(std::string("renderer: ") + what + " program: " + log_text);
  }
  return p;
}

Result<Program> link(const GlFunctions& gl, const char* vs, const char* fs, const char* what) {
  auto v = compile(gl, GL_VERTEX_SHADER, vs, what);
  if (!v) return v.error();
  auto f = compile(gl, GL_FRAGMENT_SHADER, fs, what);
  if (!f) {
    gl.DeleteShader(*v);
    return f.error();
  }
  return link_shaders(gl, {*v, *f}, what);
}

Result<Program> link_compute(const GlFunctions& gl, const char* cs, const char* what) {
  auto c = compile(gl, GL_COMPUTE_SHADER, cs, what);
  if (!c) return c.error();
  return link_shaders(gl, {*c}, what);
}

struct GpuSubmesh {
  uint32_t first_index = 0, index_count = 0;
  int texture = -1;
  std::array<float, 4> base_color{1, 1, 1, 1};
};

struct GpuModel {
  std::string name;
  GLuint vao = 0;
  std::vector<GLuint> buffers;
  std::vector<GLuint> textures;
  bool mesh = false;
  bool has_colors = false;
  bool lit = false;
  size_t vertices = 0;
  std::vector<GpuSubmesh> submeshes;
  std::optional<PointLod> lod;
  Eigen::Affine3d model_to_screen = Eigen::Affine3d::Identity();
  bool visible = true;
  float point_size_px = 2;
  scenes::PointStyle style = scenes::PointStyle::kRound;
};

struct Target {
  std::array<int, 2> size{0, 0};
  std::array<GLuint, 2> fbo{0, 0};
  std::array<GLuint, 2> color{0, 0};
  GLuint depth = 0;       // a depth texture, so late re-projection can read it
  bool two_eyes = false;  // quad-buffer: color[1] holds the right eye
  std::array<std::optional<Frustum>, 2> frusta;
};

std::vector<float> compute_vertex_normals(const scenes::Model& m) {
  std::vector<float> normals(m.positions.size(), 0.0f);
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const uint32_t i[3] = {m.indices[t], m.indices[t + 1], m.indices[t + 2]};
    if (i[0] >= m.point_count() || i[1] >= m.point_count() || i[2] >= m.point_count()) continue;
    Eigen::Vector3f p[3];
    for (int k = 0; k < 3; ++k) p[k] = Eigen::Vector3f(&m.positions[i[k] * 3]);
    const Eigen::Vector3f n = (p[1] - p[0]).cross(p[2] - p[0]);  // area-weighted
    for (int k = 0; k < 3; ++k) {
      for (int a = 0; a < 3; ++a) normals[i[k] * 3 + a] += n[a];
    }
  }
  return normals;
}

}  // namespace

struct Renderer::Impl {
  GlContext& context;
  const GlFunctions& gl;
  RendererOptions options;
  Program points, mesh, compose, overlay, reproject, fill, splat, splat_fill;
  GLuint overlay_texture = 0;  // draw_overlay's image, re-uploaded per call
  GLuint empty_vao = 0;
  std::vector<GpuModel> models;
  std::vector<GpuModel> released;                                   // see set_scene
  std::vector<std::shared_ptr<const scenes::Model>> released_data;  // their data, for matching
  SceneContent scene;
  std::array<Target, kMaxSlots> targets;
  std::array<ViewSpec, kMaxSlots> views;
  Target output_target;  // render_output_image's framebuffer
  Target canvas;         // off-screen stand-in for a window's default framebuffer (set_canvas_size)
  Target warp;           // late re-projection's splat target (colour with hole alpha, depth)
  // The compute splat's nearest depth per pixel (GL_R32UI bits) and the framebuffer that clears it.
  GLuint splat_bits = 0, splat_bits_fbo = 0;
  std::array<int, 2> splat_bits_size{0, 0};

  Status draw_overlay_into(const Image& image, std::array<int, 4> viewport_px, const std::function<void()>& bind);

  // The framebuffer clear/compose/overlay/read draw into: the window's, else the canvas.
  Result<std::array<int, 2>> bind_canvas() {
    if (context.has_default_framebuffer()) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
      return context.framebuffer_size_px();
    }
    if (!canvas.fbo[0]) return Error("renderer: the context has no window and no canvas (set_canvas_size)");
    gl.BindFramebuffer(GL_FRAMEBUFFER, canvas.fbo[0]);
    return canvas.size;
  }
  RenderStats stats;
  LodSelection selection;
  bool warned_quad_image = false;

  Impl(GlContext& c, const RendererOptions& o) : context(c), gl(c.gl()), options(o) {}

  ~Impl() {
    release_models(models);
    release_waiting();
    for (auto& t : targets) release_target(t);
    release_target(output_target);
    release_target(canvas);
    release_target(warp);
    if (splat_bits_fbo) gl.DeleteFramebuffers(1, &splat_bits_fbo);
    if (splat_bits) gl.DeleteTextures(1, &splat_bits);
    if (empty_vao) gl.DeleteVertexArrays(1, &empty_vao);
    if (overlay_texture) gl.DeleteTextures(1, &overlay_texture);
    for (Program* p : {&points, &mesh, &compose, &overlay, &reproject, &fill, &splat, &splat_fill}) {
      if (p->id) gl.DeleteProgram(p->id);
    }
  }

  Status init() {
    auto p = link(gl, shaders::kPointVertex, shaders::kPointFragment, "point");
    if (!p) return p.error();
    points = *p;
    auto m = link(gl, shaders::kMeshVertex, shaders::kMeshFragment, "mesh");
    if (!m) return m.error();
    mesh = *m;
    auto c = link(gl, shaders::kComposeVertex, shaders::kComposeFragment, "compose");
    if (!c) return c.error();
    compose = *c;
    auto o = link(gl, shaders::kComposeVertex, shaders::kOverlayFragment, "overlay");
    if (!o) return o.error();
    overlay = *o;
    auto rp = link(gl, shaders::kReprojectVertex, shaders::kReprojectFragment, "re-projection");
    if (!rp) return rp.error();
    reproject = *rp;
    const std::string fill_source = shaders::fill_fragment_source();
    auto fp = link(gl, shaders::kComposeVertex, fill_source.c_str(), "hole fill");
    if (!fp) return fp.error();
    fill = *fp;
    if (gl.has_compute && options.compute_reprojection) {
      // Where the context compiles it (OpenGL 4.3); else the point pass re-projects.
      auto sp = link_compute(gl, shaders::kReprojectSplatCompute, "re-projection splat");
      const std::string fill_compute = shaders::fill_compute_source();
      auto fb = link_compute(gl, fill_compute.c_str(), "hole fill");
      if (sp && fb) {
        splat = *sp;
        splat_fill = *fb;
      } else {
        if (sp) gl.DeleteProgram(sp->id);
        if (fb) gl.DeleteProgram(fb->id);
      }
    }
    gl.GenVertexArrays(1, &empty_vao);
    return check("renderer initialisation");
  }

  Status check(const std::string& what) {
    const GLenum e = gl.GetError();
    if (e == GL_NO_ERROR) return {};
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04x", e);
    return Error("renderer: " + what + ": OpenGL error " + code);
  }

  void release_models(std::vector<GpuModel>& list) {
    for (auto& m : list) {
      if (m.vao) gl.DeleteVertexArrays(1, &m.vao);
      if (!m.buffers.empty()) gl.DeleteBuffers(static_cast<GLsizei>(m.buffers.size()), m.buffers.data());
      if (!m.textures.empty()) gl.DeleteTextures(static_cast<GLsizei>(m.textures.size()), m.textures.data());
    }
    list.clear();
  }
  // The models the last set_scene took out, kept until the next render in case they come back.
  void release_waiting() {
    release_models(released);
    released_data.clear();
  }

  void release_target(Target& t) {
    for (int e = 0; e < 2; ++e) {
      if (t.fbo[e]) gl.DeleteFramebuffers(1, &t.fbo[e]);
      if (t.color[e]) gl.DeleteTextures(1, &t.color[e]);
    }
    if (t.depth) gl.DeleteTextures(1, &t.depth);
    t = Target{};
  }

  Status ensure_target(Target& t, std::array<int, 2> size, bool two_eyes, bool with_depth) {
    if (t.size == size && t.two_eyes == two_eyes && t.fbo[0]) return {};
    release_target(t);
    t.size = size;
    t.two_eyes = two_eyes;
    if (with_depth) {
      gl.GenTextures(1, &t.depth);
      gl.BindTexture(GL_TEXTURE_2D, t.depth);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, size[0], size[1], 0, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT,
                    nullptr);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    for (int e = 0; e < (two_eyes ? 2 : 1); ++e) {
      gl.GenTextures(1, &t.color[e]);
      gl.BindTexture(GL_TEXTURE_2D, t.color[e]);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, size[0], size[1], 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      gl.GenFramebuffers(1, &t.fbo[e]);
      gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo[e]);
      gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.color[e], 0);
      if (with_depth) gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, t.depth, 0);
      if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        release_target(t);
        return Error("renderer: framebuffer " + std::to_string(size[0]) + "x" + std::to_string(size[1]) +
                     " incomplete");
      }
    }
    return check("creating a " + std::to_string(size[0]) + "x" + std::to_string(size[1]) + " target");
  }

  GLuint upload_buffer(GLenum target, const void* data, size_t bytes) {
    GLuint b = 0;
    gl.GenBuffers(1, &b);
    gl.BindBuffer(target, b);
    gl.BufferData(target, static_cast<GLsizeiptr>(bytes), data, GL_STATIC_DRAW);
    return b;
  }

  template <class T>
  std::vector<T> gather(const std::vector<T>& src, const std::vector<uint32_t>& order, int per_vertex) {
    std::vector<T> out(order.size() * per_vertex);
    for (size_t i = 0; i < order.size(); ++i) {
      std::copy_n(&src[size_t(order[i]) * per_vertex], per_vertex, &out[i * per_vertex]);
    }
    return out;
  }

  void attribute(GLuint index, GLuint buffer, int components, GLenum type, bool normalized) {
    gl.BindBuffer(GL_ARRAY_BUFFER, buffer);
    gl.EnableVertexAttribArray(index);
    gl.VertexAttribPointer(index, components, type, normalized ? GL_TRUE : GL_FALSE, 0, nullptr);
  }

  Result<GpuModel> upload(const SceneModel& entry, const std::function<void(double)>& progress) {
    const scenes::Model& m = *entry.model;
    GpuModel g;
    g.name = entry.name;
    g.model_to_screen = entry.model_to_screen;
    g.visible = entry.visible;
    g.point_size_px = static_cast<float>(entry.point_size_px);
    g.style = entry.point_style;
    g.mesh = m.is_mesh();
    g.has_colors = m.has_colors();
    g.vertices = m.point_count();
    const size_t n = m.point_count();
    if (m.positions.size() != n * 3 || (m.has_colors() && m.colors.size() != n * 4) ||
        (m.has_normals() && m.normals.size() != n * 3) || (!m.uvs.empty() && m.uvs.size() != n * 2)) {
      return Error("model " + entry.name + ": attribute arrays do not match the vertex count " + std::to_string(n));
    }
    gl.GenVertexArrays(1, &g.vao);
    gl.BindVertexArray(g.vao);
    if (!g.mesh) {
      if (n > options.lod_min_points) {
        g.lod = build_lod(entry, progress);
        const auto& order = g.lod->order();
        const auto pos = gather(m.positions, order, 3);
        g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, pos.data(), pos.size() * sizeof(float)));
        attribute(kPosition, g.buffers.back(), 3, GL_FLOAT, false);
        if (m.has_colors()) {
          const auto col = gather(m.colors, order, 4);
          g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, col.data(), col.size()));
          attribute(kColor, g.buffers.back(), 4, GL_UNSIGNED_BYTE, true);
        }
      } else {
        g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, m.positions.data(), m.positions.size() * sizeof(float)));
        attribute(kPosition, g.buffers.back(), 3, GL_FLOAT, false);
        if (m.has_colors()) {
          g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, m.colors.data(), m.colors.size()));
          attribute(kColor, g.buffers.back(), 4, GL_UNSIGNED_BYTE, true);
        }
      }
    } else {
      for (uint32_t index : m.indices) {
        if (index >= n) return Error("model " + entry.name + ": index " + std::to_string(index) + " out of range");
      }
      g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, m.positions.data(), m.positions.size() * sizeof(float)));
      attribute(kPosition, g.buffers.back(), 3, GL_FLOAT, false);
      if (m.has_colors()) {
        g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, m.colors.data(), m.colors.size()));
        attribute(kColor, g.buffers.back(), 4, GL_UNSIGNED_BYTE, true);
      }
      g.lit = !m.has_colors();
      const std::vector<float> computed =
          (g.lit && !m.has_normals()) ? compute_vertex_normals(m) : std::vector<float>{};
      const std::vector<float>& normals = m.has_normals() ? m.normals : computed;
      if (!normals.empty()) {
        g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, normals.data(), normals.size() * sizeof(float)));
        attribute(kNormal, g.buffers.back(), 3, GL_FLOAT, false);
      }
      if (!m.uvs.empty()) {
        g.buffers.push_back(upload_buffer(GL_ARRAY_BUFFER, m.uvs.data(), m.uvs.size() * sizeof(float)));
        attribute(kUv, g.buffers.back(), 2, GL_FLOAT, false);
      }
      g.buffers.push_back(
          upload_buffer(GL_ELEMENT_ARRAY_BUFFER, m.indices.data(), m.indices.size() * sizeof(uint32_t)));
      // Errors so far are the model's, not a texture's: report them before the textures' own check.
      if (Status st = check("uploading model " + entry.name); !st) return st.error();
      for (const auto& t : m.textures) g.textures.push_back(upload_texture(t, entry.name));
      if (m.submeshes.empty()) {
        g.submeshes.push_back({0, static_cast<uint32_t>(m.indices.size()), -1, {1, 1, 1, 1}});
      }
      for (const auto& s : m.submeshes) {
        if (uint64_t(s.first_index) + s.index_count > m.indices.size()) {
          return Error("model " + entry.name + ": submesh indices out of range");
        }
        const bool texture_ok = s.texture >= 0 && s.texture < static_cast<int>(g.textures.size()) &&
                                g.textures[s.texture] != 0 && !m.uvs.empty();
        g.submeshes.push_back({s.first_index, s.index_count, texture_ok ? s.texture : -1, s.base_color});
      }
    }
    gl.BindVertexArray(0);
    if (Status s = check("uploading model " + entry.name); !s) return s.error();
    return g;
  }

  // Uploads one texture with mipmaps. A texture GL cannot hold (over GL_MAX_TEXTURE_SIZE, out of
  // memory, inconsistent) is not fatal: it returns 0 after a warning, and its submeshes are drawn
  // in their base colour.
  GLuint upload_texture(const scenes::Texture& t, const std::string& model_name) {
    auto skip = [&](const std::string& why) -> GLuint {
      log().warn("model {}: texture {} not used ({}); drawn in its base colour", model_name, t.source, why);
      return 0;
    };
    if (t.width <= 0 || t.height <= 0 || t.rgba.size() != size_t(t.width) * t.height * 4) {
      return skip("inconsistent size");
    }
    GLint max_side = 0;
    gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_side);
    if (max_side > 0 && (t.width > max_side || t.height > max_side)) {
      return skip(std::to_string(t.width) + " x " + std::to_string(t.height) + " pixels is over this GL's limit of " +
                  std::to_string(max_side));
    }
    // Model textures are stored top row first; GL's first row is v = 0 (the bottom).
    std::vector<uint8_t> flipped(t.rgba.size());
    const size_t row = size_t(t.width) * 4;
    for (int y = 0; y < t.height; ++y) std::copy_n(&t.rgba[y * row], row, &flipped[(t.height - 1 - y) * row]);
    GLuint tex = 0;
    gl.GenTextures(1, &tex);
    gl.BindTexture(GL_TEXTURE_2D, tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
    gl.GenerateMipmap(GL_TEXTURE_2D);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    if (Status st = check("texture " + t.source); !st) {
      while (gl.GetError() != GL_NO_ERROR) {
      }
      gl.DeleteTextures(1, &tex);
      return skip(st.error().message);
    }
    return tex;
  }

  PointLod build_lod(const SceneModel& entry, const std::function<void(double)>& progress) {
    const scenes::Model& m = *entry.model;
    std::filesystem::path cache;
    uint64_t bytes = 0;
    int64_t mtime = 0;
    std::error_code ec;
    if (options.lod_cache && !entry.source.empty() && std::filesystem::is_regular_file(entry.source, ec)) {
      cache = entry.source;
      cache += ".foglod";
      bytes = std::filesystem::file_size(entry.source, ec);
      mtime = std::filesystem::last_write_time(entry.source, ec).time_since_epoch().count();
      if (std::filesystem::exists(cache, ec)) {
        auto loaded = PointLod::load(cache, bytes, mtime, m.point_count(), PointLod::fingerprint(m.positions));
        if (loaded) return std::move(*loaded);
        log().info("LOD cache {} not used: {}", cache.string(), loaded.error().message);
      }
    }
    log().info("building the level-of-detail tree of {} ({} points)", entry.name, m.point_count());
    PointLod lod = PointLod::build(m.positions, options.lod, progress);
    if (!cache.empty()) {
      if (Status s = lod.save(cache, bytes, mtime); !s) log().warn("cannot cache the LOD tree: {}", s.error().message);
    }
    return lod;
  }

  void draw_models(const Frustum& f, const ViewSpec& view, int height_px, const std::vector<LodSelection>& selections) {
    const Eigen::Matrix4d vp = f.view_projection();
    const Vec3 light = scene.light_dir.normalized();
    for (size_t i = 0; i < models.size(); ++i) {
      const GpuModel& m = models[i];
      if (!m.visible) continue;
      const Eigen::Matrix4d model = m.model_to_screen.matrix();
      const Eigen::Matrix4f mvp = to_float(vp * model);
      gl.BindVertexArray(m.vao);
      if (!m.has_colors) gl.VertexAttrib4f(kColor, 1, 1, 1, 1);
      if (!m.mesh) {
        Program& p = points;
        gl.UseProgram(p.id);
        gl.UniformMatrix4fv(p.loc(gl, "mvp"), 1, GL_FALSE, mvp.data());
        const Eigen::Matrix4f mv = to_float(f.view * model);
        gl.UniformMatrix4fv(p.loc(gl, "model_view"), 1, GL_FALSE, mv.data());
        gl.Uniform1f(p.loc(gl, "point_size"), m.point_size_px);
        gl.Uniform1i(p.loc(gl, "attenuate"), m.style == scenes::PointStyle::kFixed ? 0 : 1);
        gl.Uniform1i(p.loc(gl, "round_points"), m.style == scenes::PointStyle::kRound ? 1 : 0);
        gl.Uniform1f(p.loc(gl, "reference_depth"), static_cast<float>(options.attenuation_reference_m));
        gl.Uniform1f(p.loc(gl, "max_size"), static_cast<float>(options.max_point_size_px));
        gl.Uniform1f(p.loc(gl, "intensity"), static_cast<float>(view.intensity));
        if (m.lod) {
          const LodSelection& s = selections[i];
          if (!s.firsts.empty()) {
            gl.MultiDrawArrays(GL_POINTS, s.firsts.data(), s.counts.data(), static_cast<GLsizei>(s.firsts.size()));
            ++stats.draw_calls;
          }
          stats.points_drawn += s.points;
          stats.lod_nodes_drawn += s.nodes;
        } else {
          gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(m.vertices));
          stats.points_drawn += m.vertices;
          ++stats.draw_calls;
        }
      } else {
        Program& p = mesh;
        gl.UseProgram(p.id);
        gl.UniformMatrix4fv(p.loc(gl, "mvp"), 1, GL_FALSE, mvp.data());
        const Eigen::Matrix3f normal_matrix = m.model_to_screen.linear().inverse().transpose().cast<float>();
        gl.UniformMatrix3fv(p.loc(gl, "normal_to_screen"), 1, GL_FALSE, normal_matrix.data());
        gl.Uniform1i(p.loc(gl, "lit"), m.lit ? 1 : 0);
        gl.Uniform3f(p.loc(gl, "light_dir"), float(light.x()), float(light.y()), float(light.z()));
        gl.Uniform1f(p.loc(gl, "intensity"), static_cast<float>(view.intensity));
        gl.Uniform1i(p.loc(gl, "albedo"), 0);
        gl.VertexAttrib3f(kNormal, 0, 0, 0);
        gl.VertexAttrib2f(kUv, 0, 0);
        for (const auto& s : m.submeshes) {
          gl.Uniform4f(p.loc(gl, "base_color"), s.base_color[0], s.base_color[1], s.base_color[2], s.base_color[3]);
          gl.Uniform1i(p.loc(gl, "has_texture"), s.texture >= 0 ? 1 : 0);
          if (s.texture >= 0) {
            gl.ActiveTexture(GL_TEXTURE0);
            gl.BindTexture(GL_TEXTURE_2D, m.textures[s.texture]);
          }
          gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(s.index_count), GL_UNSIGNED_INT,
                          reinterpret_cast<const void*>(uintptr_t(s.first_index) * sizeof(uint32_t)));
          stats.triangles_drawn += s.index_count / 3;
          ++stats.draw_calls;
        }
      }
    }
    gl.BindVertexArray(0);
    (void)height_px;
  }

  Result<ViewHandle> render(const ViewSpec& view, int slot) {
    if (slot < 0 || slot >= kMaxSlots) return Error("renderer: view slot " + std::to_string(slot) + " out of 0..7");
    if (view.size_px[0] <= 0 || view.size_px[1] <= 0) return Error("renderer: view size must be positive");
    const bool quad = view.stereo == scenes::StereoMode::kQuadBuffer;
    Target& t = targets[slot];
    if (Status s = ensure_target(t, view.size_px, quad, true); !s) return s.error();
    views[slot] = view;
    const int w = view.size_px[0], h = view.size_px[1];
    const ScreenCorners corners = view_corners(view.side, view.screen_width_m, view.screen_height_m);
    // The clip planes follow the scene's bounds (within the view's limits): tight planes keep the
    // depth buffer's precision where the models are.
    const ClipRange clip = fit_clip_range(scene, corners, view.eye_m, view.near_m, view.far_m);
    const Frustum mid = off_axis_frustum(corners, view.eye_m, clip.near_m, clip.far_m);
    const bool stereo = view.stereo != scenes::StereoMode::kMono;
    const auto eyes = stereo_eyes(corners, view.eye_m, view.ipd_m);
    t.frusta[0] = stereo ? off_axis_frustum(corners, eyes[0], clip.near_m, clip.far_m) : mid;
    t.frusta[1] =
        stereo ? std::optional<Frustum>(off_axis_frustum(corners, eyes[1], clip.near_m, clip.far_m)) : std::nullopt;

    // One LOD selection per view, shared by both eyes: the point budget is per view.
    std::vector<LodSelection> selections(models.size());
    size_t lod_budget_left = options.point_budget_per_view;
    size_t lod_points_total = 0;
    for (const auto& m : models) {
      if (m.visible && m.lod) lod_points_total += m.lod->point_count();
    }
    for (size_t i = 0; i < models.size(); ++i) {
      if (!models[i].lod || !models[i].visible || view.intensity <= 0) continue;
      // Each cloud gets a share of the budget proportional to its size.
      const size_t share = lod_points_total ? size_t(double(options.point_budget_per_view) *
                                                     double(models[i].lod->point_count()) / double(lod_points_total))
                                            : 0;
      models[i].lod->select(mid, models[i].model_to_screen, h, std::min(share, lod_budget_left), selections[i]);
      lod_budget_left -= std::min(lod_budget_left, selections[i].points);
    }

    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_TRUE);
    gl.Enable(GL_PROGRAM_POINT_SIZE);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_SCISSOR_TEST);
    const auto& bg = scene.background;
    const float k = static_cast<float>(std::clamp(view.intensity, 0.0, 1.0));
    auto clear = [&](GLbitfield bits) {
      gl.ClearColor(float(bg[0]) * k, float(bg[1]) * k, float(bg[2]) * k, 1.0f);
      gl.ClearDepth(1.0);
      gl.Clear(bits);
    };
    auto draw_eye = [&](const Frustum& f) {
      if (view.intensity > 0) draw_models(f, view, h, selections);
    };
    using scenes::StereoMode;
    switch (view.stereo) {
      case StereoMode::kMono:
        gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo[0]);
        gl.Viewport(0, 0, w, h);
        clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        draw_eye(*t.frusta[0]);
        break;
      case StereoMode::kSideBySide:
      case StereoMode::kTopBottom: {
        gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo[0]);
        gl.Viewport(0, 0, w, h);
        clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        const bool sbs = view.stereo == StereoMode::kSideBySide;
        // Left eye: left half, or top half (GL's y runs upwards).
        if (sbs)
          gl.Viewport(0, 0, w / 2, h);
        else
          gl.Viewport(0, h - h / 2, w, h / 2);
        draw_eye(*t.frusta[0]);
        if (sbs)
          gl.Viewport(w / 2, 0, w - w / 2, h);
        else
          gl.Viewport(0, 0, w, h - h / 2);
        draw_eye(*t.frusta[1]);
        break;
      }
      case StereoMode::kAnaglyph:
        gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo[0]);
        gl.Viewport(0, 0, w, h);
        clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        gl.ColorMask(GL_TRUE, GL_FALSE, GL_FALSE, GL_TRUE);
        draw_eye(*t.frusta[0]);
        gl.Clear(GL_DEPTH_BUFFER_BIT);
        gl.ColorMask(GL_FALSE, GL_TRUE, GL_TRUE, GL_TRUE);
        draw_eye(*t.frusta[1]);
        gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        break;
      case StereoMode::kQuadBuffer:
        for (int e = 0; e < 2; ++e) {
          gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo[e]);
          gl.Viewport(0, 0, w, h);
          clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
          draw_eye(*t.frusta[e]);
        }
        break;
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    if (Status s = check("rendering the " + std::string(to_string(view.side)) + " view"); !s) return s.error();
    return ViewHandle{slot};
  }

  // The compute splat of slot target `t` through `reproject` (P0 NDC to P1 clip) into warp's colour
  // (alpha 0 where nothing landed) and splat_bits (each pixel's nearest depth).
  Status splat_into_warp(const Target& t, const Eigen::Matrix4f& reproject_m) {
    const int w = t.size[0], h = t.size[1];
    if (splat_bits_size != t.size) {
      if (splat_bits_fbo) gl.DeleteFramebuffers(1, &splat_bits_fbo);
      if (splat_bits) gl.DeleteTextures(1, &splat_bits);
      gl.GenTextures(1, &splat_bits);
      gl.BindTexture(GL_TEXTURE_2D, splat_bits);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, w, h, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      gl.GenFramebuffers(1, &splat_bits_fbo);
      gl.BindFramebuffer(GL_FRAMEBUFFER, splat_bits_fbo);
      gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, splat_bits, 0);
      if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
        return Error("renderer: re-projection depth target incomplete");
      }
      splat_bits_size = t.size;
    }
    gl.Disable(GL_SCISSOR_TEST);
    gl.BindFramebuffer(GL_FRAMEBUFFER, splat_bits_fbo);
    const GLuint far_bits[4] = {0xFFFFFFFFu, 0, 0, 0};
    gl.ClearBufferuiv(GL_COLOR, 0, far_bits);
    gl.BindFramebuffer(GL_FRAMEBUFFER, warp.fbo[0]);
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);

    gl.UseProgram(splat.id);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, t.color[0]);
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_2D, t.depth);
    gl.Uniform1i(splat.loc(gl, "src_color"), 0);
    gl.Uniform1i(splat.loc(gl, "src_depth"), 1);
    gl.UniformMatrix4fv(splat.loc(gl, "reproject"), 1, GL_FALSE, reproject_m.data());
    gl.BindImageTexture(0, splat_bits, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
    gl.BindImageTexture(1, warp.color[0], 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    const GLuint groups_x = GLuint((w + 7) / 8), groups_y = GLuint((h + 7) / 8);
    for (int pass = 0; pass < 2; ++pass) {
      gl.Uniform1i(splat.loc(gl, "pass"), pass);
      gl.DispatchCompute(groups_x, groups_y, 1);
      gl.MemoryBarrier(pass == 0 ? GL_SHADER_IMAGE_ACCESS_BARRIER_BIT
                                 : GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
    }
    gl.BindImageTexture(0, 0, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
    gl.BindImageTexture(1, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    return check("re-projecting (compute splat)");
  }

  // Late re-projection of a mono view to `eye` (see Renderer::reproject_view).
  Result<bool> reproject_to(int slot, const Vec3& eye) {
    if (slot < 0 || slot >= kMaxSlots || !targets[slot].fbo[0] || !targets[slot].frusta[0]) {
      return Error("renderer: no view rendered in that slot");
    }
    Target& t = targets[slot];
    ViewSpec& view = views[slot];
    if (view.stereo != scenes::StereoMode::kMono || view.intensity <= 0) return false;
    if (Status s = ensure_target(warp, t.size, false, true); !s) return s.error();
    const ScreenCorners corners = view_corners(view.side, view.screen_width_m, view.screen_height_m);
    const ClipRange clip = fit_clip_range(scene, corners, eye, view.near_m, view.far_m);
    const Frustum late = off_axis_frustum(corners, eye, clip.near_m, clip.far_m);
    const Eigen::Matrix4f m = to_float(late.view_projection() * t.frusta[0]->view_projection().inverse());
    const int w = t.size[0], h = t.size[1];

    const bool compute = splat.id != 0;
    if (compute) {
      if (Status s = splat_into_warp(t, m); !s) return s.error();
    } else {
      gl.BindFramebuffer(GL_FRAMEBUFFER, warp.fbo[0]);
      gl.Viewport(0, 0, w, h);
      gl.Disable(GL_SCISSOR_TEST);
      gl.Disable(GL_BLEND);
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthFunc(GL_LESS);
      gl.DepthMask(GL_TRUE);
      gl.Enable(GL_PROGRAM_POINT_SIZE);
      gl.ClearColor(0, 0, 0, 0);
      gl.ClearDepth(1.0);
      gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      gl.UseProgram(reproject.id);
      gl.ActiveTexture(GL_TEXTURE0);
      gl.BindTexture(GL_TEXTURE_2D, t.color[0]);
      gl.ActiveTexture(GL_TEXTURE1);
      gl.BindTexture(GL_TEXTURE_2D, t.depth);
      gl.Uniform1i(reproject.loc(gl, "src_color"), 0);
      gl.Uniform1i(reproject.loc(gl, "src_depth"), 1);
      gl.Uniform2i(reproject.loc(gl, "size"), w, h);
      gl.UniformMatrix4fv(reproject.loc(gl, "reproject"), 1, GL_FALSE, m.data());
      gl.BindVertexArray(empty_vao);
      gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(w) * h);
    }

    // The holes filled back into the view's own colour image (its depth stays P0's).
    const auto& bg = scene.background;
    const float k = static_cast<float>(std::clamp(view.intensity, 0.0, 1.0));
    if (compute) {
      gl.UseProgram(splat_fill.id);
      gl.ActiveTexture(GL_TEXTURE0);
      gl.BindTexture(GL_TEXTURE_2D, warp.color[0]);
      gl.ActiveTexture(GL_TEXTURE1);
      gl.BindTexture(GL_TEXTURE_2D, splat_bits);
      gl.Uniform1i(splat_fill.loc(gl, "splat_color"), 0);
      gl.Uniform1i(splat_fill.loc(gl, "splat_depth"), 1);
      gl.Uniform3f(splat_fill.loc(gl, "background"), float(bg[0]) * k, float(bg[1]) * k, float(bg[2]) * k);
      gl.Uniform1i(splat_fill.loc(gl, "radius"), kFillRadiusPx);
      gl.BindImageTexture(0, t.color[0], 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
      gl.DispatchCompute(GLuint((w + 7) / 8), GLuint((h + 7) / 8), 1);
      gl.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
      gl.BindImageTexture(0, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
      gl.ActiveTexture(GL_TEXTURE0);
    } else {
      gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo[0]);
      gl.Viewport(0, 0, w, h);
      gl.Disable(GL_DEPTH_TEST);
      gl.UseProgram(fill.id);
      gl.ActiveTexture(GL_TEXTURE0);
      gl.BindTexture(GL_TEXTURE_2D, warp.color[0]);
      gl.ActiveTexture(GL_TEXTURE1);
      gl.BindTexture(GL_TEXTURE_2D, warp.depth);
      gl.Uniform1i(fill.loc(gl, "splat_color"), 0);
      gl.Uniform1i(fill.loc(gl, "splat_depth"), 1);
      gl.Uniform3f(fill.loc(gl, "background"), float(bg[0]) * k, float(bg[1]) * k, float(bg[2]) * k);
      gl.Uniform1i(fill.loc(gl, "radius"), kFillRadiusPx);
      gl.BindVertexArray(empty_vao);
      gl.DrawArrays(GL_TRIANGLES, 0, 3);
      gl.BindVertexArray(0);
      gl.ActiveTexture(GL_TEXTURE0);
      gl.Enable(GL_DEPTH_TEST);
      gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    t.frusta[0] = late;
    view.eye_m = eye;
    if (Status s = check("re-projecting the " + std::string(to_string(view.side)) + " view"); !s) return s.error();
    return true;
  }

  Result<Image> read(GLuint fbo, std::array<int, 2> size) {
    Image image{size[0], size[1], std::vector<uint8_t>(size_t(size[0]) * size[1] * 4)};
    std::vector<uint8_t> raw(image.rgba.size());
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, size[0], size[1], GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    if (Status s = check("reading back pixels"); !s) return s.error();
    const size_t row = size_t(size[0]) * 4;
    for (int y = 0; y < size[1]; ++y) std::copy_n(&raw[(size[1] - 1 - y) * row], row, &image.rgba[y * row]);
    return image;
  }

  Result<const Target*> rendered(ViewHandle v) const {
    if (v.slot < 0 || v.slot >= kMaxSlots || !targets[v.slot].fbo[0])
      return Error("renderer: no view rendered in that slot");
    return &targets[v.slot];
  }

  Status draw_compose(GLuint texture, const scenes::OutputConfig& output, std::array<int, 4> viewport) {
    const OutputMapping mapping(output.size_px[0], output.size_px[1], output.mirror_x, output.warp_corners_px);
    if (!mapping.ok()) return Error("output " + output.name + ": warp_corners_px is degenerate or folds the image");
    gl.Disable(GL_DEPTH_TEST);
    gl.Viewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    gl.UseProgram(compose.id);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, texture);
    gl.Uniform1i(compose.loc(gl, "view_image"), 0);
    const Eigen::Matrix3f inv = mapping.inverse_homography().cast<float>();
    gl.UniformMatrix3fv(compose.loc(gl, "inverse_homography"), 1, GL_FALSE, inv.data());
    gl.Uniform1i(compose.loc(gl, "warp"), output.warp_corners_px ? 1 : 0);
    gl.Uniform1i(compose.loc(gl, "mirror_x"), output.mirror_x ? 1 : 0);
    gl.Uniform2f(compose.loc(gl, "output_size"), float(output.size_px[0]), float(output.size_px[1]));
    gl.Uniform4f(compose.loc(gl, "viewport"), float(viewport[0]), float(viewport[1]), float(viewport[2]),
                 float(viewport[3]));
    gl.BindVertexArray(empty_vao);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.BindVertexArray(0);
    gl.Enable(GL_DEPTH_TEST);
    return check("composing output " + output.name);
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create(GlContext& context, const RendererOptions& options) {
  auto impl = std::make_unique<Impl>(context, options);
  if (Status s = impl->init(); !s) return s.error();
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

Status Renderer::set_scene(const SceneContent& content, const std::function<void(double)>& progress) {
  // A model whose data the current scene, or the scene replaced by the call before, already shows
  // (the same shared data, e.g. an exhibit's model added again to every new scene) keeps its
  // buffers and LOD tree: no upload, no tree rebuilt on this thread.
  Impl& d = *impl_;
  struct Held {
    const scenes::Model* data;
    GpuModel* gpu;
  };
  std::vector<Held> held;
  for (size_t j = 0; j < d.scene.models.size() && j < d.models.size(); ++j) {
    held.push_back({d.scene.models[j].model.get(), &d.models[j]});
  }
  for (size_t j = 0; j < d.released.size(); ++j) held.push_back({d.released_data[j].get(), &d.released[j]});
  std::vector<GpuModel*> reuse(content.models.size(), nullptr);
  std::vector<bool> taken(held.size(), false);
  for (size_t i = 0; i < content.models.size(); ++i) {
    for (size_t j = 0; j < held.size(); ++j) {
      if (!taken[j] && content.models[i].model && held[j].data == content.models[i].model.get()) {
        reuse[i] = held[j].gpu;
        taken[j] = true;
        break;
      }
    }
  }
  std::vector<GpuModel> uploaded(content.models.size());
  size_t total = 0, done = 0;
  for (size_t i = 0; i < content.models.size(); ++i) {
    if (!reuse[i] && content.models[i].model) total += content.models[i].model->point_count();
  }
  for (size_t i = 0; i < content.models.size(); ++i) {
    const auto& entry = content.models[i];
    if (!entry.model) return Error("model " + entry.name + ": no model data");
    if (reuse[i]) continue;
    const size_t n = entry.model->point_count();
    auto sub_progress = [&](double f) {
      if (progress && total) progress((double(done) + f * double(n)) / double(total));
    };
    auto g = d.upload(entry, sub_progress);
    if (!g) {
      // Free what this call uploaded; the previous scene stays.
      d.release_models(uploaded);
      return g.error();
    }
    uploaded[i] = std::move(*g);
    ++d.stats.models_uploaded;
    done += n;
  }
  for (size_t i = 0; i < content.models.size(); ++i) {
    if (!reuse[i]) continue;
    GpuModel& g = uploaded[i];
    g = std::move(*reuse[i]);
    *reuse[i] = GpuModel{};  // nothing left there to free
    ++d.stats.models_kept;
    const auto& entry = content.models[i];
    g.name = entry.name;
    g.model_to_screen = entry.model_to_screen;
    g.visible = entry.visible;
    g.point_size_px = static_cast<float>(entry.point_size_px);
    g.style = entry.point_style;
  }
  // What the scene before held and this one does not waits until the next render (a model taken
  // out and added again before then is kept); what waited from the call before goes now.
  d.release_models(d.released);
  d.released.clear();
  d.released_data.clear();
  for (size_t j = 0; j < d.scene.models.size() && j < d.models.size(); ++j) {
    if (!d.models[j].vao) continue;
    d.released.push_back(std::move(d.models[j]));
    d.models[j] = GpuModel{};  // a moved-from model still holds its GL names
    d.released_data.push_back(d.scene.models[j].model);
  }
  d.release_models(d.models);
  d.models = std::move(uploaded);
  d.scene = content;
  if (progress) progress(1.0);
  return {};
}

const SceneContent& Renderer::scene() const { return impl_->scene; }

Status Renderer::set_model_transform(size_t model, const Eigen::Affine3d& model_to_screen) {
  if (model >= impl_->models.size()) {
    return Error("renderer: set_model_transform: no model " + std::to_string(model) + " (the scene has " +
                 std::to_string(impl_->models.size()) + ")");
  }
  impl_->models[model].model_to_screen = model_to_screen;
  impl_->scene.models[model].model_to_screen = model_to_screen;
  return {};
}

Status Renderer::set_canvas_size(std::array<int, 2> size_px) {
  if (impl_->context.has_default_framebuffer()) return {};
  if (size_px[0] <= 0 || size_px[1] <= 0) return Error("renderer: set_canvas_size: the size must be positive");
  return impl_->ensure_target(impl_->canvas, size_px, false, false);
}

std::array<int, 2> Renderer::canvas_size_px() const {
  return impl_->context.has_default_framebuffer() ? impl_->context.framebuffer_size_px() : impl_->canvas.size;
}

Status Renderer::set_model_visible(size_t model, bool visible) {
  if (model >= impl_->models.size()) {
    return Error("renderer: set_model_visible: no model " + std::to_string(model) + " (the scene has " +
                 std::to_string(impl_->models.size()) + ")");
  }
  impl_->models[model].visible = visible;
  impl_->scene.models[model].visible = visible;
  return {};
}

Status Renderer::clear_default_framebuffer(std::array<double, 3> color) {
  auto bound = impl_->bind_canvas();
  if (!bound) return bound.error();
  const auto& gl = impl_->gl;
  const auto size = *bound;
  gl.Viewport(0, 0, size[0], size[1]);
  gl.ClearColor(float(color[0]), float(color[1]), float(color[2]), 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  return impl_->check("clearing the window");
}

Status Renderer::draw_overlay(const Image& image, std::array<int, 4> viewport_px) {
  if (!impl_->context.has_default_framebuffer() && !impl_->canvas.fbo[0]) {
    return Error("renderer: the context has no window and no canvas (set_canvas_size)");
  }
  return impl_->draw_overlay_into(image, viewport_px, [this] { (void)impl_->bind_canvas(); });
}

Status Renderer::draw_view_overlay(ViewHandle view, const Image& image, std::array<int, 4> rect_px) {
  auto t = impl_->rendered(view);
  if (!t) return t.error();
  const GLuint fbo = (*t)->fbo[0];
  const int h = (*t)->size[1];
  // The rectangle counts from the view image's top-left; GL viewports from the bottom-left.
  return impl_->draw_overlay_into(image, {rect_px[0], h - rect_px[1] - rect_px[3], rect_px[2], rect_px[3]},
                                  [this, fbo] { impl_->gl.BindFramebuffer(GL_FRAMEBUFFER, fbo); });
}

Status Renderer::Impl::draw_overlay_into(const Image& image, std::array<int, 4> viewport_px,
                                         const std::function<void()>& bind) {
  if (image.width <= 0 || image.height <= 0 || image.rgba.size() != size_t(image.width) * size_t(image.height) * 4) {
    return Error("renderer: draw_overlay: the image is empty or its size does not match its pixels");
  }
  auto& impl = *this;
  const auto& gl = impl.gl;
  if (!impl.overlay_texture) {
    gl.GenTextures(1, &impl.overlay_texture);
    gl.BindTexture(GL_TEXTURE_2D, impl.overlay_texture);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, impl.overlay_texture);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  bind();
  gl.Disable(GL_DEPTH_TEST);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl.Viewport(viewport_px[0], viewport_px[1], viewport_px[2], viewport_px[3]);
  gl.UseProgram(impl.overlay.id);
  gl.Uniform1i(impl.overlay.loc(gl, "overlay_image"), 0);
  gl.Uniform4f(impl.overlay.loc(gl, "viewport"), float(viewport_px[0]), float(viewport_px[1]), float(viewport_px[2]),
               float(viewport_px[3]));
  gl.BindVertexArray(impl.empty_vao);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  gl.BindVertexArray(0);
  gl.Disable(GL_BLEND);
  gl.Enable(GL_DEPTH_TEST);
  return impl.check("drawing an overlay");
}

Result<ViewHandle> Renderer::render_view(const ViewSpec& view, int slot) {
  impl_->release_waiting();  // the scene is drawn: what set_scene took out is not coming back
  return impl_->render(view, slot);
}

Result<bool> Renderer::reproject_view(ViewHandle view, const Vec3& eye_m) {
  return impl_->reproject_to(view.slot, eye_m);
}

bool Renderer::reprojects_with_compute() const { return impl_->splat.id != 0; }

void Renderer::set_point_budget_per_view(size_t points) {
  impl_->options.point_budget_per_view = std::max<size_t>(1, points);
}
size_t Renderer::point_budget_per_view() const { return impl_->options.point_budget_per_view; }

Result<Image> Renderer::read_view(ViewHandle view) {
  auto t = impl_->rendered(view);
  if (!t) return t.error();
  return impl_->read((*t)->fbo[0], (*t)->size);
}

Result<Image> Renderer::render_output_image(ViewHandle view, const scenes::OutputConfig& output) {
  auto t = impl_->rendered(view);
  if (!t) return t.error();
  if ((*t)->size != output.size_px) {
    return Error("output " + output.name + ": the view was rendered at another size than size_px");
  }
  if ((*t)->two_eyes && !impl_->warned_quad_image) {
    impl_->warned_quad_image = true;
    log().warn("output {}: quad-buffer stereo needs a stereo window; images show the left eye", output.name);
  }
  Target& out = impl_->output_target;
  if (Status s = impl_->ensure_target(out, output.size_px, false, false); !s) return s.error();
  impl_->gl.BindFramebuffer(GL_FRAMEBUFFER, out.fbo[0]);
  if (Status s = impl_->draw_compose((*t)->color[0], output, {0, 0, output.size_px[0], output.size_px[1]}); !s) {
    return s.error();
  }
  return impl_->read(out.fbo[0], out.size);
}

Status Renderer::compose_output(ViewHandle view, const scenes::OutputConfig& output, std::array<int, 4> viewport_px) {
  auto t = impl_->rendered(view);
  if (!t) return t.error();
  const auto& gl = impl_->gl;
  if (auto bound = impl_->bind_canvas(); !bound) return bound.error().with_context("output " + output.name);
  if ((*t)->two_eyes && impl_->context.quad_buffer_stereo()) {
    for (int e = 0; e < 2; ++e) {
      gl.DrawBuffer(e == 0 ? GL_BACK_LEFT : GL_BACK_RIGHT);
      if (Status s = impl_->draw_compose((*t)->color[e], output, viewport_px); !s) return s;
    }
    gl.DrawBuffer(GL_BACK);
    return {};
  }
  return impl_->draw_compose((*t)->color[0], output, viewport_px);
}

Result<Image> Renderer::read_default_framebuffer(std::array<int, 4> rect_px) {
  const auto& gl = impl_->gl;
  if (auto bound = impl_->bind_canvas(); !bound) return bound.error();
  Image image{rect_px[2], rect_px[3], std::vector<uint8_t>(size_t(rect_px[2]) * rect_px[3] * 4)};
  std::vector<uint8_t> raw(image.rgba.size());
  if (impl_->context.has_default_framebuffer()) gl.ReadBuffer(GL_BACK);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(rect_px[0], rect_px[1], rect_px[2], rect_px[3], GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
  if (Status s = impl_->check("reading the window"); !s) return s.error();
  const size_t row = size_t(rect_px[2]) * 4;
  for (int y = 0; y < rect_px[3]; ++y) std::copy_n(&raw[(rect_px[3] - 1 - y) * row], row, &image.rgba[y * row]);
  return image;
}

std::optional<Frustum> Renderer::frustum(ViewHandle view, int eye) const {
  if (view.slot < 0 || view.slot >= kMaxSlots || eye < 0 || eye > 1) return std::nullopt;
  return impl_->targets[view.slot].frusta[eye];
}

void Renderer::finish() { impl_->gl.Finish(); }
const RenderStats& Renderer::stats() const { return impl_->stats; }
void Renderer::reset_stats() { impl_->stats = {}; }

ViewSpec make_view_spec(const scenes::Installation& installation, const scenes::OutputConfig& output,
                        const PlannedView& planned) {
  ViewSpec v;
  v.side = output.view;
  v.eye_m = planned.eye_m;
  v.intensity = planned.intensity;
  v.stereo = output.stereo;
  v.ipd_m = planned.ipd_m > 0 ? planned.ipd_m : installation.viewer.ipd_m;  // the side's owner's IPD
  v.near_m = installation.viewer.near_m;
  v.far_m = installation.viewer.far_m;
  v.size_px = output.size_px;
  v.screen_width_m = installation.screen_width_m;
  v.screen_height_m = installation.screen_height_m;
  return v;
}

Result<SceneContent> load_scene_content(const scenes::Scene& scene, const ModelLoader& load,
                                        std::optional<double> film_height_m) {
  SceneContent content;
  content.background = scene.background;
  content.light_dir = scene.light_dir;
  for (size_t i = 0; i < scene.models.size(); ++i) {
    const auto& entry = scene.models[i];
    auto model = load(entry);
    if (!model) {
      return model.error().with_context(scene.file.string() + ": models[" + std::to_string(i) + "]");
    }
    const bool floor = entry.fit && entry.fit->anchor == scenes::FitAnchor::kFloor;
    if (floor && !film_height_m) {
      return Error(scene.file.string() + ": models[" + std::to_string(i) +
                   "].fit.anchor: \"floor\" needs the installation's screen.height_m, which this caller did not give");
    }
    SceneModel m;
    m.name = entry.name.empty() ? entry.path.stem().string() : entry.name;
    // Units, up axis and fit, then position, rotation and scale.
    m.model_to_screen = entry.placement(model->bounds, film_height_m.value_or(0.0));
    m.model = std::make_shared<const scenes::Model>(std::move(*model));
    m.point_size_px = entry.point_size_px;
    m.point_style = entry.point_style;
    m.source = entry.path;
    content.models.push_back(std::move(m));
  }
  return content;
}

}  // namespace fog::viewer
