# Tests of the touch module: the LMS200 driver/emulator part and the pipeline part.
foreach(part lms200 pipeline)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
  endif()
endforeach()

# Exit codes of `scan` and `touch` when no scanner or no TUIO came up, and --tuio HOST:PORT forms.
if(TARGET fogscreen)
  add_test(NAME touch.exit_codes
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes_test.sh $<TARGET_FILE:fogscreen> ${CMAKE_CURRENT_BINARY_DIR}/exit_codes)
  set_tests_properties(touch.exit_codes PROPERTIES LABELS integration TIMEOUT 120)
endif()
