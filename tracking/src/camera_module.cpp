// The entry point fog::tracking looks up when it loads this library for a camera source
// (camera_loader.cpp): the library is opened only by a process that tracks with a camera, so
// the others never load OpenCV's video, object detection and ArUco stacks.
#include "camera_loader.hpp"
#include "fog/tracking/camera.hpp"

extern "C" __attribute__((visibility("default"))) void fog_tracking_camera_make_source(
    const fog::tracking::TrackingConfig* config, const std::filesystem::path* base_dir,
    fog::Result<std::unique_ptr<fog::tracking::HeadSource>>* out) {
  *out = fog::tracking::make_camera_source(*config, *base_dir);
}
