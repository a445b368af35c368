# The calibration app end to end against the LMS200 emulator (real pty, real driver).
if(TARGET fogscreen AND TARGET fogscreen-calibrate)
  add_test(NAME calibration.touch_end_to_end
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/touch_calibration_e2e.sh $<TARGET_FILE:fogscreen>
                   $<TARGET_FILE:fogscreen-calibrate> ${CMAKE_CURRENT_BINARY_DIR}/touch_e2e)
  set_tests_properties(calibration.touch_end_to_end PROPERTIES LABELS integration TIMEOUT 180)
endif()
if(TARGET fogscreen AND TARGET fogscreen-calibrate)
  add_test(NAME calibration.tracker_projector_camera_cli
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_cli_test.sh $<TARGET_FILE:fogscreen>
                   $<TARGET_FILE:fogscreen-calibrate> ${CMAKE_CURRENT_BINARY_DIR}/cli)
  set_tests_properties(calibration.tracker_projector_camera_cli PROPERTIES LABELS integration TIMEOUT 180)
endif()
