# calibration: solvers (homography, rigid/similarity, camera intrinsics), the headless procedures
# (touch targets, tracker points, projector corner pin) and the fogscreen-calibrate app.
# OpenCV stays PRIVATE: public headers only use Eigen and core types.
fog_module(calibration)
# touch and tracking join as their modules land (they are written in parallel).
set(_fog_calibration_public fog::core)
foreach(dep touch tracking)
  if(TARGET fog_${dep})
    list(APPEND _fog_calibration_public fog::${dep})
  endif()
endforeach()
target_link_libraries(fog_calibration
  PUBLIC ${_fog_calibration_public}
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco nlohmann_json::nlohmann_json)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp")
  file(GLOB _fog_calibrate_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp")
  set(_fog_calibrate_libs fog::calibration CLI11::CLI11 glfw opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
  if(TARGET fog_scenes)
    list(APPEND _fog_calibrate_libs fog::scenes)
  endif()
  fog_app(fogscreen-calibrate SOURCES ${_fog_calibrate_sources} LIBS ${_fog_calibrate_libs})
endif()
