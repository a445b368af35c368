# Tests of the touch pipeline (src/pipeline/): unit tests on synthetic scans, and integration tests
# through the LMS200 emulator's pty and loopback sockets.
fog_test(touch_pipeline_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/touch_calibration_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/touch_pipeline_test.cpp
  LIBS fog::touch LABELS unit TIMEOUT 120)

# TUIO output decoded by liblo, an OSC implementation independent of our encoder (loopback sockets).
fog_test(touch_tuio_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/touch_tuio_test.cpp
  LIBS fog::touch PkgConfig::LIBLO LABELS integration TIMEOUT 120)

# The daemon end to end: emulator pty -> fogscreen touch -> TUIO on loopback -> oscdump.
add_test(NAME touch.emulator_to_tuio
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/touch_e2e_test.sh $<TARGET_FILE:fogscreen> ${CMAKE_CURRENT_BINARY_DIR}/e2e)
set_tests_properties(touch.emulator_to_tuio PROPERTIES LABELS integration TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Recorded buildings (../shared/data/lms) as clutter: no touch without a finger, every finger found.
fog_test(touch_real_clutter_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/touch_real_clutter_test.cpp
  LIBS fog::touch LABELS unit TIMEOUT 120)
