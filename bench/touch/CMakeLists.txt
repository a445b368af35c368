# Benchmarks of the touch module: the LMS200 driver/emulator part and the pipeline part.
foreach(part lms200 pipeline latency)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
  endif()
endforeach()
