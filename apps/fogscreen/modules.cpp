#include "modules.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace fog::app {

namespace {

// The entry point every command module exports (module_entry.cpp).
using ModuleEntry = std::vector<CommandInfo>* (*)();
constexpr const char* kModuleEntry = "fogscreen_module_commands";

fs::path executable_folder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : exe.parent_path();
}

}  // namespace

const std::vector<CommandPlace>& command_places() {
  static const std::vector<CommandPlace> places = [] {
    std::vector<CommandPlace> p = {
#include "command_places.inc"
    };
    std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    return p;
  }();
  return places;
}

const CommandPlace* find_command(std::string_view name) {
  for (const auto& p : command_places()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

Result<std::vector<CommandInfo>*> commands_of(const CommandPlace& place) {
  if (place.module.empty()) return &command_registry();
  static std::map<std::string, std::vector<CommandInfo>*, std::less<>> loaded;
  if (auto it = loaded.find(place.module); it != loaded.end()) return it->second;
  const std::string file = std::string(place.module) + ".so";
  const fs::path folder = executable_folder();
  std::string tried;
  for (const fs::path& candidate : {folder / FOG_MODULE_DIR / file, folder / file}) {
    std::error_code ec;
    if (!fs::exists(candidate, ec)) {
      tried += (tried.empty() ? "" : ", ") + candidate.lexically_normal().string() + " (absent)";
      continue;
    }
    // RTLD_LOCAL: the module's symbols stay its own (it has its own registry); never closed, since
    // the registered functions are its code.
    void* handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) return Error("cannot load the command module " + candidate.string() + ": " + dlerror());
    auto entry = reinterpret_cast<ModuleEntry>(dlsym(handle, kModuleEntry));
    if (!entry) return Error(candidate.string() + ": not a fogscreen command module (no " + kModuleEntry + ")");
    std::vector<CommandInfo>* commands = entry();
    loaded.emplace(std::string(place.module), commands);
    return commands;
  }
  return Error("the command module " + file + " of '" + std::string(place.name) + "' was not found: " + tried);
}

}  // namespace fog::app
