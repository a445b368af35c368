# Tests of the tracking module. Unit tests use no sockets; the network tests (loopback UDP/TCP with
# the emulated senders) are integration tests.
fog_test(tracking_test
  SOURCES tracker_calibration_test.cpp head_filter_test.cpp tracking_config_test.cpp codec_test.cpp
          camera_test.cpp recording_test.cpp multi_head_filter_test.cpp
  LIBS fog::tracking fog::tracking_camera opencv_core opencv_imgproc opencv_aruco opencv_imgcodecs opencv_videoio
  LABELS unit TIMEOUT 120)
fog_test(tracking_network_test
  SOURCES network_test.cpp hostile_network_test.cpp
  LIBS fog::tracking
  LABELS integration TIMEOUT 120)
add_dependencies(tracking_network_test fog_tracking_camera)

foreach(parser opentrack vrpn_stream head_recording tracker_calibration)
  fog_fuzzer(fuzz_tracking_${parser} SOURCES fuzz/fuzz_${parser}.cpp LIBS fog::tracking
             CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_${parser})
endforeach()

# `fogscreen track` end to end: path source with --json/--record, replay, opentrack over loopback.
add_test(NAME tracking.track_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/track_cli_test.sh $<TARGET_FILE:fogscreen> ${CMAKE_CURRENT_BINARY_DIR}/track_cli)
set_tests_properties(tracking.track_cli PROPERTIES LABELS integration TIMEOUT 120)
