# Tests of the calibration module: solvers on synthetic data with known ground truth (unit), the
# headless procedures (unit), and the app end to end against the LMS200 emulator (integration).
file(GLOB _fog_calibration_unit_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
fog_test(calibration_test SOURCES ${_fog_calibration_unit_sources}
         LIBS fog::calibration opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco
         LABELS unit TIMEOUT 120)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt")
  add_subdirectory(integration)
endif()
