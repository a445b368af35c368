// Camera sources live in fog::tracking_camera (OpenCV); fog::tracking opens that library on the
// first camera source a process builds (dlopen, from the folder fog::tracking itself was loaded
// from, then the system's library path), so no other process loads OpenCV. Thread-safe.
#pragma once

#include <filesystem>
#include <memory>

#include "fog/core/result.hpp"
#include "fog/tracking/head_source.hpp"
#include "fog/tracking/tracking_config.hpp"

extern "C" {
// The entry point fog::tracking_camera exports (camera_module.cpp): make_camera_source() into *out
// (C linkage returns nothing a C caller could not hold).
using FogTrackingCameraMakeSource = void (*)(const fog::tracking::TrackingConfig* config,
                                             const std::filesystem::path* base_dir,
                                             fog::Result<std::unique_ptr<fog::tracking::HeadSource>>* out);
}

namespace fog::tracking {

// make_camera_source() through the camera library; an error names the library and why it could
// not be opened ("tracking.source \"camera-face\": cannot load libfog_tracking_camera.so.0: ...").
Result<std::unique_ptr<HeadSource>> load_camera_source(const TrackingConfig& config,
                                                       const std::filesystem::path& base_dir);

}  // namespace fog::tracking
