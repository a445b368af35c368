// Model loaders: PLY (ascii and both binary flavours, every scalar type), PCD (ascii, binary,
// binary_compressed), OBJ/MTL with textures, glTF 2.0 (.gltf/.glb). Errors name the file and the
// line (text formats) or byte offset (binary). Non-finite vertices are dropped and counted. No
// allocation is sized by a declared count before the data proves it exists. Loaders may be called
// from several threads at once; a big PLY element is parsed on all cores by threads of the call's
// own (joined before it returns), and `progress` is only ever called on the calling thread.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "fog/core/file.hpp"
#include "fog/core/result.hpp"
#include "fog/scenes/model.hpp"

namespace fog::scenes {

struct LoadOptions {
  bool load_textures = true;             // false: skip decoding images (fogscreen info)
  std::function<void(double)> progress;  // 0..1, called from the loading thread; may be empty
  // Largest model file load_model opens, bytes (default: 16 GiB or physical memory if smaller).
  uint64_t max_file_bytes = default_max_file_bytes();
  // Files a model names (glTF buffers and images, OBJ mtllib and textures) must lie inside the
  // model's own folder: a path that leaves it ("../../etc/passwd", an absolute path) is refused
  // with an error naming the model and the path. true allows such paths (trusted content only).
  bool allow_outside_paths = false;
};

// Picks the loader by extension (.ply, .pcd, .obj, .gltf, .glb); case-insensitive.
Result<Model> load_model(const std::filesystem::path& path, const LoadOptions& options = {});

// Parsers over bytes already in memory; `name` is used in error messages. Used by the fuzzers.
Result<Model> parse_ply(std::string_view data, const std::string& name, const LoadOptions& options = {});
Result<Model> parse_pcd(std::string_view data, const std::string& name, const LoadOptions& options = {});
// `base_dir` resolves mtllib and texture paths.
Result<Model> parse_obj(std::string_view data, const std::string& name, const std::filesystem::path& base_dir,
                        const LoadOptions& options = {});
Result<Model> parse_gltf(std::string_view data, const std::string& name, const std::filesystem::path& base_dir,
                         bool binary, const LoadOptions& options = {});

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
// Writes x/y/z (float), nx/ny/nz when present, red/green/blue (uchar) when present (alpha too when
// some vertex is not opaque), and faces.
Status write_ply(const std::filesystem::path& path, const Model& model,
                 PlyFormat format = PlyFormat::kBinaryLittleEndian);

// Texture limits, checked on the image header before anything is decoded: a side longer than
// kMaxTextureSidePx (the GL_MAX_TEXTURE_SIZE of current desktop GPUs and Mesa's llvmpipe) or more
// than kMaxTextureBytes of RGBA (8192 x 8192) is refused. A loader that meets such a texture keeps
// the model and draws it with its base colour, with a warning in Model::warnings.
inline constexpr int kMaxTextureSidePx = 16384;
inline constexpr size_t kMaxTextureBytes = size_t(256) << 20;

// Decodes a PNG/JPEG file into an RGBA texture; over-limit images fail with the file, the declared
// size and the limit.
Result<Texture> load_texture(const std::filesystem::path& path);
// The same on bytes in memory (`name` for messages). Used by the loaders and the fuzzer.
Result<Texture> decode_texture(std::string_view data, const std::string& name);

}  // namespace fog::scenes
