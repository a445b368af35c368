#include "fog/scenes/loaders.hpp"

#include <stb_image.h>

#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"
#include "loader_util.hpp"

namespace fog::scenes {

bool decode_image(const unsigned char* data, size_t size, Texture& out, std::string& error) {
  int w = 0, h = 0, comp = 0;
  if (size > static_cast<size_t>(INT32_MAX)) {
    error = "image too large";
    return false;
  }
  unsigned char* pixels = stbi_load_from_memory(data, static_cast<int>(size), &w, &h, &comp, 4);
  if (!pixels) {
    error = stbi_failure_reason() ? stbi_failure_reason() : "cannot decode image";
    return false;
  }
  out.width = w;
  out.height = h;
  out.rgba.assign(pixels, pixels + static_cast<size_t>(w) * static_cast<size_t>(h) * 4);
  stbi_image_free(pixels);
  return true;
}

Result<Texture> load_texture(const std::filesystem::path& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  Texture t;
  std::string err;
  if (!decode_image(reinterpret_cast<const unsigned char*>(bytes->data()), bytes->size(), t, err)) {
    return Error(path.string() + ": cannot decode image (" + err + ")");
  }
  t.source = path.string();
  return t;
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
