// libFuzzer: the installation and scene readers on arbitrary text, nesting included. Whatever the
// input, parse_json either refuses it or returns a tree no deeper than kJsonMaxDepth (checked here
// without recursion), and the readers then return a value or an error, never crash or recurse
// into the stack.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "fog/core/config.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/scenes/scene.hpp"

namespace {

int depth_of(const fog::Json& root) {
  int deepest = 0;
  std::vector<std::pair<const fog::Json*, int>> stack{{&root, root.is_structured() ? 1 : 0}};
  while (!stack.empty()) {
    auto [node, depth] = stack.back();
    stack.pop_back();
    deepest = std::max(deepest, depth);
    if (!node->is_structured()) continue;
    for (const auto& child : *node) stack.push_back({&child, child.is_structured() ? depth + 1 : depth});
  }
  return deepest;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (auto json = fog::parse_json(text, "fuzz.json"); json && depth_of(*json) > fog::kJsonMaxDepth) __builtin_trap();
  (void)fog::scenes::parse_installation(text, "/fuzz/installation.json");
  auto scene = fog::scenes::parse_scene(text, "/fuzz/scenes/scene.json");
  if (scene) {
    for (const auto& m : scene->models) {
      // Paths stay inside the scene's folder under the default policy.
      if (!m.path.empty() && !fog::scenes::path_is_within(m.path, "/fuzz/scenes")) __builtin_trap();
      if (!m.dataset.empty() && !fog::scenes::path_is_within(m.dataset, "/fuzz/scenes")) __builtin_trap();
    }
  }
  return 0;
}
