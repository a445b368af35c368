# One benchmark program per hot path, grouped by module: bench/<module>/.
foreach(module IN LISTS FOG_MODULES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt" AND (TARGET fog_${module} OR module STREQUAL "integration"))
    add_subdirectory(${module})
  endif()
endforeach()
