# tracking: head pose sources (camera face/marker, opentrack UDP, VRPN TCP, simulated path, replay),
# filtering and prediction, the tracker->S transform. Socket code stays PRIVATE.
# Two libraries, so that only a process that tracks with a camera loads OpenCV:
#   fog::tracking         everything but the camera; builds a camera source through the library
#                         below, opened with dlopen on first use (src/camera_loader.cpp)
#   fog::tracking_camera  the face and marker trackers and the camera source (src/camera.cpp,
#                         OpenCV video, object detection, ArUco); link it to use camera.hpp directly
set(_camera_sources src/camera.cpp src/camera_module.cpp)
fog_module(tracking EXCLUDE ${_camera_sources})
fog_module(tracking_camera SOURCES ${_camera_sources})
target_link_libraries(fog_tracking
  PUBLIC fog::core
  PRIVATE Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(fog_tracking PRIVATE
  FOG_TRACKING_CAMERA_LIBRARY="$<TARGET_SONAME_FILE_NAME:fog_tracking_camera>")
target_link_libraries(fog_tracking_camera
  PUBLIC fog::tracking
  PRIVATE opencv_core opencv_imgproc opencv_objdetect opencv_calib3d opencv_videoio opencv_aruco
          opencv_imgcodecs Threads::Threads)
# A target that links fog::tracking and may build a camera source lists fog_tracking_camera in
# add_dependencies (fog::runtime, the apps), so the library it opens is built with it.
