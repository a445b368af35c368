# The calibration app end to end (real pty, real driver, real files): the touch procedure against
# the LMS200 emulator, and tracker/projector/camera headless with the runtime's tools reading the
# files they write.
foreach(_case IN ITEMS "touch_end_to_end;touch_calibration_e2e.sh;touch_e2e"
                       "tracker_projector_camera_cli;calibrate_cli_test.sh;cli")
  list(GET _case 0 _name)
  list(GET _case 1 _script)
  list(GET _case 2 _dir)
  add_test(NAME calibration.${_name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${_script} $<TARGET_FILE:fogscreen>
                   $<TARGET_FILE:fogscreen-calibrate> ${CMAKE_CURRENT_BINARY_DIR}/${_dir})
  # Real-time emulator runs: alone on the CI cores (see fog_test's RUN_SERIAL).
  set_tests_properties(calibration.${_name} PROPERTIES LABELS integration TIMEOUT 180 RUN_SERIAL TRUE)
endforeach()
