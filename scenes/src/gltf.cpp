// glTF 2.0 reader (.gltf with external or data-URI buffers, .glb) on top of tinygltf: triangle
// primitives with POSITION, NORMAL, TEXCOORD_0, COLOR_0, base-colour factor and texture; node
// transforms applied. Every accessor is bounds-checked here before it is read.
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <map>

#include <Eigen/Geometry>

#include "fog/core/file.hpp"
#include "fog/scenes/loaders.hpp"
#include "loader_util.hpp"

namespace fog::scenes {

namespace {

// Image callback: decode with stb ourselves, and turn a failure into a warning so that a mesh
// with a broken or missing texture still loads.
struct ImageContext {
  bool load = true;
  Model* model = nullptr;
};

bool load_image(tinygltf::Image* image, const int index, std::string* /*err*/, std::string* /*warn*/, int, int,
                const unsigned char* bytes, int size, void* user) {
  auto* ctx = static_cast<ImageContext*>(user);
  if (!ctx->load) return true;
  Texture t;
  std::string error;
  if (size <= 0 || !decode_image(bytes, static_cast<size_t>(size), t, error)) {
    ctx->model->add_warning("corrupt texture", "image " + std::to_string(index) + " not decoded: " + error);
    return true;
  }
  image->width = t.width;
  image->height = t.height;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image = std::move(t.rgba);
  return true;
}

// File callbacks: every buffer or image URI goes through the bounded reader and must stay inside
// the model's folder (tinygltf's own callbacks would shell-expand the path and read anything).
struct FsContext {
  std::string base_dir;  // as handed to tinygltf, which joins it with each URI
  std::string name;
  bool allow_outside = false;
  uint64_t max_bytes = 0;
};

// The URI as written: tinygltf hands over base_dir + "/" + uri.
std::string_view uri_of(const FsContext& ctx, std::string_view path) {
  if (!ctx.base_dir.empty() && path.size() > ctx.base_dir.size() &&
      path.substr(0, ctx.base_dir.size()) == ctx.base_dir && path[ctx.base_dir.size()] == '/') {
    path.remove_prefix(ctx.base_dir.size() + 1);
  }
  return path;
}

bool fs_exists(const std::string& path, void* user) {
  // Only the model's own folder is searched (tinygltf would also try the working directory); the
  // read then says why a path is refused or cannot be opened.
  const auto* ctx = static_cast<const FsContext*>(user);
  return ctx->base_dir.empty() || uri_of(*ctx, path).size() != path.size();
}

std::string fs_expand(const std::string& path, void* /*user*/) { return path; }

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  const auto* ctx = static_cast<const FsContext*>(user);
  const std::string_view uri = uri_of(*ctx, path);
  auto resolved = resolve_inside(ctx->base_dir, uri, ctx->name, ctx->allow_outside);
  if (!resolved) {
    if (err) *err += resolved.error().message;
    return false;
  }
  auto bytes = read_file(*resolved, ctx->max_bytes);
  if (!bytes) {
    if (err) *err += bytes.error().message;
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

bool fs_write(std::string* err, const std::string& /*path*/, const std::vector<unsigned char>& /*data*/, void*) {
  if (err) *err += "writing is not supported";
  return false;
}

struct AccessorView {
  const unsigned char* data = nullptr;
  size_t count = 0;
  size_t stride = 0;
  int components = 0;
  int component_type = 0;
  bool normalized = false;
};

int component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return 8;
  }
  return 0;
}

Result<AccessorView> view_accessor(const tinygltf::Model& g, int index, const std::string& what) {
  if (index < 0 || static_cast<size_t>(index) >= g.accessors.size()) {
    return Error("accessor " + std::to_string(index) + " (" + what + ") does not exist");
  }
  const auto& a = g.accessors[index];
  AccessorView v;
  v.count = a.count;
  v.components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  v.component_type = a.componentType;
  v.normalized = a.normalized;
  const int cs = component_size(a.componentType);
  if (v.components <= 0 || cs == 0)
    return Error("accessor " + std::to_string(index) + " (" + what + ") has an unsupported type");
  if (a.sparse.isSparse)
    return Error("accessor " + std::to_string(index) + " (" + what + ") is sparse (not supported)");
  if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= g.bufferViews.size()) {
    return Error("accessor " + std::to_string(index) + " (" + what + ") has no valid bufferView");
  }
  const auto& bv = g.bufferViews[a.bufferView];
  if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= g.buffers.size()) {
    return Error("bufferView " + std::to_string(a.bufferView) + " refers to a missing buffer");
  }
  const auto& buf = g.buffers[bv.buffer].data;
  const size_t elem = static_cast<size_t>(cs) * static_cast<size_t>(v.components);
  v.stride = bv.byteStride ? bv.byteStride : elem;
  const size_t begin = bv.byteOffset + a.byteOffset;
  const size_t needed = v.count == 0 ? 0 : (v.count - 1) * v.stride + elem;
  if (v.stride < elem || bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset ||
      a.byteOffset > bv.byteLength || needed > bv.byteLength - a.byteOffset) {
    return Error("accessor " + std::to_string(index) + " (" + what + ") reads " + std::to_string(needed) +
                 " bytes at buffer offset " + std::to_string(begin) + " beyond its bufferView (" +
                 std::to_string(bv.byteLength) + " bytes) or buffer (" + std::to_string(buf.size()) + " bytes)");
  }
  v.data = buf.data() + begin;
  return v;
}

double read_component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      auto v = static_cast<int8_t>(*p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
  return 0;
}

double get(const AccessorView& v, size_t i, int c) {
  return read_component(v.data + i * v.stride + static_cast<size_t>(c * component_size(v.component_type)),
                        v.component_type, v.normalized);
}

Eigen::Matrix4d node_matrix(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m(r, c) = n.matrix[static_cast<size_t>(c * 4 + r)];
    }
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3) t.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized());
  if (n.scale.size() == 3) t.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  return t.matrix();
}

class GltfBuilder {
 public:
  GltfBuilder(const tinygltf::Model& g, Model& out) : g_(g), out_(out) {}

  Status add_mesh(int mesh_index, const Eigen::Matrix4d& xf) {
    if (mesh_index < 0 || static_cast<size_t>(mesh_index) >= g_.meshes.size()) {
      return Error("node refers to mesh " + std::to_string(mesh_index) + " which does not exist");
    }
    const Eigen::Matrix3d nxf = xf.topLeftCorner<3, 3>().inverse().transpose();
    for (const auto& prim : g_.meshes[mesh_index].primitives) {
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
        out_.add_warning("skipped primitive", "mesh " + std::to_string(mesh_index) + ": primitive mode " +
                                                  std::to_string(prim.mode) + " (only triangles are drawn)");
        continue;
      }
      auto it = prim.attributes.find("POSITION");
      if (it == prim.attributes.end())
        return Error("mesh " + std::to_string(mesh_index) + ": primitive without POSITION");
      auto pos = view_accessor(g_, it->second, "POSITION");
      if (!pos) return pos.error();
      if (pos->components != 3) return Error("mesh " + std::to_string(mesh_index) + ": POSITION must be VEC3");
      const size_t base = out_.point_count();
      const size_t n = pos->count;
      auto optional_attr = [&](const char* name, int comps_min) -> Result<std::optional<AccessorView>> {
        auto a = prim.attributes.find(name);
        if (a == prim.attributes.end()) return std::optional<AccessorView>{};
        auto v = view_accessor(g_, a->second, name);
        if (!v) return v.error();
        if (v->count != n || v->components < comps_min) {
          return Error(std::string(name) + " accessor has " + std::to_string(v->count) + " elements, POSITION has " +
                       std::to_string(n));
        }
        return std::optional<AccessorView>(*v);
      };
      auto nrm = optional_attr("NORMAL", 3);
      if (!nrm) return nrm.error();
      auto uv = optional_attr("TEXCOORD_0", 2);
      if (!uv) return uv.error();
      auto col = optional_attr("COLOR_0", 3);
      if (!col) return col.error();
      if (*col) any_color_ = true;
      if (*nrm) any_normal_ = true;
      if (*uv) any_uv_ = true;
      // Attributes a model lacks so far are not padded per vertex: a primitive that brings one
      // pads the vertices before it once (finish() pads the ones after).
      if (*nrm && normals_.size() < base * 3) normals_.resize(base * 3, 0.f);
      if (*uv && uvs_.size() < base * 2) uvs_.resize(base * 2, 0.f);
      if (*col && colors_.size() < base * 4) colors_.resize(base * 4, 255);
      reserve_big(out_.positions, (base + n) * 3);  // huge pages before the first touch
      if (any_normal_) reserve_big(normals_, (base + n) * 3);
      if (any_uv_) reserve_big(uvs_, (base + n) * 2);
      if (any_color_) reserve_big(colors_, (base + n) * 4);
      const bool identity = xf == Eigen::Matrix4d::Identity();
      const bool float_pos = pos->component_type == TINYGLTF_COMPONENT_TYPE_FLOAT;
      // Positions straight from the buffer into the model's array: float ones without a node
      // transform (the common case) as one block copy when tightly packed.
      out_.positions.resize((base + n) * 3);
      float* dst = out_.positions.data() + base * 3;
      if (identity && float_pos && pos->stride == 12) {
        if (n) std::memcpy(dst, pos->data, n * 12);
      } else if (identity && float_pos) {
        for (size_t i = 0; i < n; ++i) std::memcpy(dst + i * 3, pos->data + i * pos->stride, 12);
      } else {
        for (size_t i = 0; i < n; ++i) {
          Eigen::Vector4d q = xf * Eigen::Vector4d(get(*pos, i, 0), get(*pos, i, 1), get(*pos, i, 2), 1.0);
          dst[i * 3] = static_cast<float>(q.x()), dst[i * 3 + 1] = static_cast<float>(q.y());
          dst[i * 3 + 2] = static_cast<float>(q.z());
        }
      }
      for (size_t i = 0; i < n && (any_normal_ || any_uv_ || any_color_); ++i) {
        if (*nrm) {
          Eigen::Vector3d nn =
              (nxf * Eigen::Vector3d(get(**nrm, i, 0), get(**nrm, i, 1), get(**nrm, i, 2))).normalized();
          normals_.push_back(static_cast<float>(nn.x()));
          normals_.push_back(static_cast<float>(nn.y()));
          normals_.push_back(static_cast<float>(nn.z()));
        } else if (any_normal_) {
          for (int k = 0; k < 3; ++k) normals_.push_back(0.f);
        }
        if (*uv) {
          // glTF's v runs down the image; the model type uses GL's convention (v up).
          uvs_.push_back(static_cast<float>(get(**uv, i, 0)));
          uvs_.push_back(static_cast<float>(1.0 - get(**uv, i, 1)));
        } else if (any_uv_) {
          uvs_.push_back(0.f), uvs_.push_back(0.f);
        }
        if (*col) {
          uint8_t c[4] = {255, 255, 255, 255};
          for (int k = 0; k < std::min(4, (*col)->components); ++k) {
            double v = get(**col, i, k);
            if ((*col)->component_type != TINYGLTF_COMPONENT_TYPE_FLOAT && !(*col)->normalized) v /= 255.0;
            c[k] = static_cast<uint8_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5);
          }
          for (uint8_t b : c) colors_.push_back(b);
        } else if (any_color_) {
          for (int k = 0; k < 4; ++k) colors_.push_back(255);
        }
      }
      Submesh sm;
      sm.first_index = static_cast<uint32_t>(out_.indices.size());
      if (prim.indices >= 0) {
        auto idx = view_accessor(g_, prim.indices, "indices");
        if (!idx) return idx.error();
        if (idx->components != 1) return Error("indices accessor must be SCALAR");
        // The spec allows unsigned integers only; a float accessor's values (NaN, 1e36) are no index.
        if (idx->component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            idx->component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            idx->component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
          return Error("mesh " + std::to_string(mesh_index) + ": indices accessor " + std::to_string(prim.indices) +
                       " has componentType " + std::to_string(idx->component_type) +
                       " (indices must be unsigned byte 5121, short 5123 or int 5125)");
        }
        // Whole triangles only (a trailing partial one is ignored), written in place; the first
        // index out of range is the error.
        const size_t first = out_.indices.size(), count = idx->count / 3 * 3;
        resize_big(out_.indices, first + count);
        uint32_t* out = out_.indices.data() + first;
        const bool u32 = idx->component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        size_t bad = SIZE_MAX;
        double bad_value = 0;
        if (u32 && idx->stride == 4) {
          uint32_t worst = 0;
          if (count) std::memcpy(out, idx->data, count * 4);
          for (size_t i = 0; i < count; ++i) worst = std::max(worst, out[i]);
          if (worst >= n) {
            for (size_t i = 0; i < count && bad == SIZE_MAX; ++i)
              if (out[i] >= n) bad = i, bad_value = out[i];
          }
          if (base)
            for (size_t i = 0; i < count; ++i) out[i] += static_cast<uint32_t>(base);
        } else {
          for (size_t i = 0; i < count && bad == SIZE_MAX; ++i) {
            double v;
            if (u32) {
              uint32_t raw;
              std::memcpy(&raw, idx->data + i * idx->stride, 4);
              v = raw;
            } else {
              v = get(*idx, i, 0);
            }
            if (!(v >= 0 && v < static_cast<double>(n))) bad = i, bad_value = v;
            out[i] = static_cast<uint32_t>(base + static_cast<size_t>(bad == SIZE_MAX ? v : 0));
          }
        }
        if (bad != SIZE_MAX) {
          return Error("mesh " + std::to_string(mesh_index) + ": index " +
                       std::to_string(static_cast<int64_t>(bad_value)) + " out of range (" + std::to_string(n) +
                       " vertices)");
        }
      } else {
        for (size_t i = 0; i + 2 < n; i += 3) {
          out_.indices.insert(out_.indices.end(), {static_cast<uint32_t>(base + i), static_cast<uint32_t>(base + i + 1),
                                                   static_cast<uint32_t>(base + i + 2)});
        }
      }
      sm.index_count = static_cast<uint32_t>(out_.indices.size()) - sm.first_index;
      if (prim.material >= 0 && static_cast<size_t>(prim.material) < g_.materials.size()) {
        const auto& pbr = g_.materials[prim.material].pbrMetallicRoughness;
        for (size_t k = 0; k < 4 && k < pbr.baseColorFactor.size(); ++k)
          sm.base_color[k] = static_cast<float>(pbr.baseColorFactor[k]);
        sm.texture = texture_for(pbr.baseColorTexture.index);
      }
      if (sm.index_count) out_.submeshes.push_back(sm);
    }
    return Status::Ok();
  }

  Status add_node(int index, const Eigen::Matrix4d& parent, int depth) {
    if (index < 0 || static_cast<size_t>(index) >= g_.nodes.size())
      return Error("node " + std::to_string(index) + " does not exist");
    if (depth > 64) return Error("node hierarchy deeper than 64 (a cycle?)");
    const auto& node = g_.nodes[index];
    Eigen::Matrix4d xf = parent * node_matrix(node);
    if (node.mesh >= 0) {
      if (auto s = add_mesh(node.mesh, xf); !s) return s;
    }
    for (int c : node.children) {
      if (auto s = add_node(c, xf, depth + 1); !s) return s;
    }
    return Status::Ok();
  }

  void finish() {
    const size_t n = out_.point_count();
    if (any_color_) colors_.resize(n * 4, 255), out_.colors = std::move(colors_);
    if (any_normal_) normals_.resize(n * 3, 0.f), out_.normals = std::move(normals_);
    if (any_uv_) uvs_.resize(n * 2, 0.f), out_.uvs = std::move(uvs_);
  }

 private:
  int texture_for(int tex_index) {
    if (tex_index < 0 || static_cast<size_t>(tex_index) >= g_.textures.size()) return -1;
    int src = g_.textures[tex_index].source;
    if (src < 0 || static_cast<size_t>(src) >= g_.images.size()) return -1;
    if (auto it = image_to_texture_.find(src); it != image_to_texture_.end()) return it->second;
    const auto& img = g_.images[src];
    Texture t;
    t.source = img.uri.empty() ? "embedded:" + std::to_string(src) : img.uri;
    if (img.width > 0 && img.height > 0 && img.image.size() == static_cast<size_t>(img.width) * img.height * 4) {
      t.width = img.width;
      t.height = img.height;
      t.rgba = img.image;
    }
    out_.textures.push_back(std::move(t));
    int id = static_cast<int>(out_.textures.size()) - 1;
    image_to_texture_[src] = id;
    return id;
  }

  const tinygltf::Model& g_;
  Model& out_;
  std::vector<float> normals_, uvs_;
  std::vector<uint8_t> colors_;
  bool any_color_ = false, any_normal_ = false, any_uv_ = false;
  std::map<int, int> image_to_texture_;
};

}  // namespace

Result<Model> parse_gltf(std::string_view data, const std::string& name, const std::filesystem::path& base_dir,
                         bool binary, const LoadOptions& options) {
  Model model;
  model.format = binary ? "glb" : "gltf";
  tinygltf::TinyGLTF loader;
  ImageContext ctx{options.load_textures, &model};
  loader.SetImageLoader(load_image, &ctx);
  FsContext fs_ctx{base_dir.string(), name, options.allow_outside_paths, options.max_file_bytes};
  loader.SetFsCallbacks({fs_exists, fs_expand, fs_read, fs_write, &fs_ctx});
  tinygltf::Model g;
  std::string err, warn;
  if (data.size() > UINT32_MAX) return Error(name + ": file too large for glTF");
  bool ok = binary ? loader.LoadBinaryFromMemory(&g, &err, &warn, reinterpret_cast<const unsigned char*>(data.data()),
                                                 static_cast<unsigned>(data.size()), base_dir.string())
                   : loader.LoadASCIIFromString(&g, &err, &warn, data.data(), static_cast<unsigned>(data.size()),
                                                base_dir.string());
  if (!warn.empty()) model.add_warning("glTF", warn);
  if (!ok) return Error(name + ": invalid glTF: " + (err.empty() ? std::string("unknown error") : err));
  GltfBuilder builder(g, model);
  Status st;
  if (!g.scenes.empty()) {
    int s = g.defaultScene >= 0 && static_cast<size_t>(g.defaultScene) < g.scenes.size() ? g.defaultScene : 0;
    for (int n : g.scenes[s].nodes) {
      st = builder.add_node(n, Eigen::Matrix4d::Identity(), 0);
      if (!st) break;
    }
  } else {
    for (size_t m = 0; m < g.meshes.size() && st; ++m)
      st = builder.add_mesh(static_cast<int>(m), Eigen::Matrix4d::Identity());
  }
  if (!st) return st.error().with_context(name);
  builder.finish();
  for (const auto& t : model.textures) {
    if (t.rgba.empty() && options.load_textures)
      model.add_warning("missing texture", t.source + " missing or undecodable; drawn untextured");
  }
  size_t non_finite = 0;
  for (float v : model.positions) non_finite += !std::isfinite(v);
  if (non_finite) return Error(name + ": " + std::to_string(non_finite) + " non-finite vertex coordinates");
  model.recompute_bounds();
  if (options.progress) options.progress(1.0);
  return model;
}

}  // namespace fog::scenes
