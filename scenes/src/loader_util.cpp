#include "loader_util.hpp"

#include <sys/mman.h>

#include <cstdint>

namespace fog::scenes {

void advise_huge_pages(void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  if (!p || bytes < 2 * kHuge) return;
  const auto begin = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
}

void populate_pages(void* p, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  constexpr uintptr_t kPage = 4096;
  constexpr size_t kWorthIt = size_t{256} << 10;  // below this, the heap's pages are mostly there
  if (!p || bytes < kWorthIt) return;
  const auto begin = (reinterpret_cast<uintptr_t>(p) + kPage - 1) & ~(kPage - 1);
  const auto end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kPage - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);  // EINVAL: older kernel
#else
  (void)p, (void)bytes;
#endif
}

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
