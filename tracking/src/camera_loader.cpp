#include "camera_loader.hpp"

#include <dlfcn.h>

#include <mutex>
#include <string>

namespace fog::tracking {
namespace {

struct CameraLibrary {
  FogTrackingCameraMakeSource make = nullptr;
  std::string error;
};

// This library's own folder (build tree or install prefix), where the camera library sits too.
std::filesystem::path own_folder() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&load_camera_source), &info) == 0 || !info.dli_fname) return {};
  return std::filesystem::path(info.dli_fname).parent_path();
}

const CameraLibrary& camera_library() {
  static const CameraLibrary library = [] {
    CameraLibrary l;
    const std::string name = FOG_TRACKING_CAMERA_LIBRARY;
    const auto beside = own_folder() / name;
    void* handle = ::dlopen(beside.c_str(), RTLD_NOW | RTLD_LOCAL);
    std::string why = handle ? "" : ::dlerror();
    if (!handle) handle = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);  // the system's library path
    if (!handle) {
      l.error = "cannot load " + name + " (" + (why.empty() ? std::string(::dlerror()) : why) + ")";
      return l;
    }
    l.make = reinterpret_cast<FogTrackingCameraMakeSource>(::dlsym(handle, "fog_tracking_camera_make_source"));
    if (!l.make) l.error = name + " has no camera source entry point (a mismatched build?)";
    return l;  // stays loaded for the process's life
  }();
  return library;
}

}  // namespace

Result<std::unique_ptr<HeadSource>> load_camera_source(const TrackingConfig& config,
                                                       const std::filesystem::path& base_dir) {
  const CameraLibrary& library = camera_library();
  if (!library.make) return Error("tracking.source \"" + config.source + "\": " + library.error);
  Result<std::unique_ptr<HeadSource>> out = Error("tracking.source \"" + config.source + "\": no source made");
  library.make(&config, &base_dir, &out);
  return out;
}

}  // namespace fog::tracking
