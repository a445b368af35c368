#include "fog/scenes/loaders.hpp"

#include <stb_image.h>

#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"
#include "loader_util.hpp"

namespace fog::scenes {

bool decode_image(const unsigned char* data, size_t size, Texture& out, std::string& error) {
  int w = 0, h = 0, comp = 0;
  if (size > static_cast<size_t>(INT32_MAX)) {
    error = "image file of " + std::to_string(size) + " bytes is too large";
    return false;
  }
  // The header's size first: decoding a 20000 x 20000 PNG costs 1.6 GB before anything can object.
  // (When the header cannot be read here, stbi_load below fails on it with the real reason: the
  // info call tries every format and keeps the last one's complaint.)
  if (stbi_info_from_memory(data, static_cast<int>(size), &w, &h, &comp)) {
    const size_t bytes = static_cast<size_t>(w) * static_cast<size_t>(h) * 4;
    if (w > kMaxTextureSidePx || h > kMaxTextureSidePx) {
      error = "image is " + std::to_string(w) + " x " + std::to_string(h) + " pixels, over the limit of " +
              std::to_string(kMaxTextureSidePx) + " pixels a side";
      return false;
    }
    if (bytes > kMaxTextureBytes) {
      error = "image is " + std::to_string(w) + " x " + std::to_string(h) + " pixels (" + std::to_string(bytes >> 20) +
              " MiB as RGBA), over the texture budget of " + std::to_string(kMaxTextureBytes >> 20) + " MiB";
      return false;
    }
  }
  unsigned char* pixels = stbi_load_from_memory(data, static_cast<int>(size), &w, &h, &comp, 4);
  if (!pixels) {
    const std::string why = stbi_failure_reason() ? stbi_failure_reason() : "cannot decode image";
    // stb_image refuses, on the header, images of over 1 GiB in their own channel count.
    error = why != "too large" ? why
                               : "the header declares over 1 GiB of pixels (textures are limited to " +
                                     std::to_string(kMaxTextureSidePx) + " pixels a side and " +
                                     std::to_string(kMaxTextureBytes >> 20) + " MiB)";
    return false;
  }
  out.width = w;
  out.height = h;
  out.rgba.assign(pixels, pixels + static_cast<size_t>(w) * static_cast<size_t>(h) * 4);
  stbi_image_free(pixels);
  return true;
}

Result<Texture> decode_texture(std::string_view data, const std::string& name) {
  Texture t;
  std::string err;
  if (!decode_image(reinterpret_cast<const unsigned char*>(data.data()), data.size(), t, err)) {
    return Error(name + ": cannot decode image (" + err + ")");
  }
  t.source = name;
  return t;
}

Result<Texture> load_texture(const std::filesystem::path& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  return decode_texture(*bytes, path.string());
}

Result<Model> load_model(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string ext = to_lower(path.extension().string());
  if (ext != ".ply" && ext != ".pcd" && ext != ".obj" && ext != ".gltf" && ext != ".glb") {
    return Error(path.string() + ": unknown model format \"" + ext + "\" (expected .ply, .pcd, .obj, .gltf or .glb)");
  }
  auto file = MappedFile::open(path, options.max_file_bytes);
  if (!file) return file.error();
  const std::string_view data = file->view();
  const std::string name = path.string();
  if (ext == ".ply") return parse_ply(data, name, options);
  if (ext == ".pcd") return parse_pcd(data, name, options);
  if (ext == ".obj") return parse_obj(data, name, path.parent_path(), options);
  return parse_gltf(data, name, path.parent_path(), ext == ".glb", options);
}

}  // namespace fog::scenes
