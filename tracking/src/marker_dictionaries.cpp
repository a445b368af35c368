// The marker dictionary names a `tracking.marker.dictionary` may take, without OpenCV: the
// config is read by every tool, the dictionaries themselves are built only by the camera
// library (camera.cpp maps each name to its cv::aruco dictionary; camera_test checks that the
// two lists agree).
#include "fog/tracking/camera.hpp"

namespace fog::tracking {

const std::vector<std::string>& marker_dictionary_names() {
  static const std::vector<std::string> names = {
      "DICT_4X4_50",        "DICT_4X4_100",        "DICT_4X4_250",       "DICT_4X4_1000",      "DICT_5X5_50",
      "DICT_5X5_100",       "DICT_5X5_250",        "DICT_5X5_1000",      "DICT_6X6_50",        "DICT_6X6_100",
      "DICT_6X6_250",       "DICT_6X6_1000",       "DICT_7X7_50",        "DICT_7X7_100",       "DICT_7X7_250",
      "DICT_7X7_1000",      "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_16h5", "DICT_APRILTAG_25h9", "DICT_APRILTAG_36h10",
      "DICT_APRILTAG_36h11"};
  return names;
}

}  // namespace fog::tracking
