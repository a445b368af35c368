# Tests of the touch pipeline (src/pipeline/): unit tests on synthetic scans, and integration tests
# through the LMS200 emulator's pty and loopback sockets.
fog_test(touch_pipeline_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/touch_calibration_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/touch_pipeline_test.cpp
  LIBS fog::touch LABELS unit TIMEOUT 120)
