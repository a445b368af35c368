# Benchmarks of the reconstruction module: laser flow/localization part and stereo part.
foreach(part laser stereo)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
  endif()
endforeach()
