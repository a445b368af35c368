#include "loader_util.hpp"

#include <algorithm>
#include <cstdint>

namespace fog::scenes {

Result<std::filesystem::path> resolve_inside(const std::filesystem::path& base_dir, std::string_view rel,
                                             const std::string& naming_file, bool allow_outside) {
  const std::filesystem::path base = base_dir.empty() ? std::filesystem::path(".") : base_dir;
  const std::filesystem::path wanted(rel);
  const std::filesystem::path joined = (base / wanted).lexically_normal();
  if (allow_outside) return joined;
  const auto inside = joined.lexically_relative(base.lexically_normal());
  const bool leaves = wanted.is_absolute() || wanted.has_root_name() || inside.empty() ||
                      (inside.begin() != inside.end() && *inside.begin() == "..");
  if (leaves) {
    return Error(naming_file + ": path \"" + std::string(rel) + "\" leaves the model's folder " + base.string() +
                 " (refused; a trusted installation may allow it with allow_outside_paths)");
  }
  return joined;
}

}  // namespace fog::scenes
