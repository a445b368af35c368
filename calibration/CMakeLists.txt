# calibration: solvers (homography, rigid/similarity, camera intrinsics), the headless procedures
# (touch targets, tracker points, projector corner pin) and the calibration check.
# OpenCV stays PRIVATE: public headers only use Eigen and core types.
fog_module(calibration)
target_link_libraries(fog_calibration
  PUBLIC fog::core fog::touch fog::tracking
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco nlohmann_json::nlohmann_json)
