# Helpers that keep one folder = one library target, and tests/benches/fuzzers uniform.

set(FOG_EXPORTED_TARGETS "" CACHE INTERNAL "")

function(fog_project_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
  if(FOG_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# fog_module(<name> [NO_EXPORT] [SOURCES files...] [EXCLUDE files...]) builds fog_<name> (alias
# fog::<name>) with public headers in <folder>/include/fog/... . Without SOURCES: from
# <folder>/src/**.cpp less the EXCLUDE files; with SOURCES: a second library of the same folder
# from those files (both paths relative to the folder), sharing its include/ and src/, so that a
# command that needs only part of a module does not load the rest (fog::tracking_camera beside
# fog::tracking, fog::site beside fog::runtime). Link dependencies are added by the caller.
function(fog_module name)
  cmake_parse_arguments(ARG "NO_EXPORT" "" "SOURCES;EXCLUDE" ${ARGN})
  if(ARG_SOURCES)
    set(sources ${ARG_SOURCES})
  else()
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
    foreach(_excluded IN LISTS ARG_EXCLUDE)
      list(REMOVE_ITEM sources "${CMAKE_CURRENT_SOURCE_DIR}/${_excluded}")
    endforeach()
  endif()
  add_library(fog_${name} SHARED ${sources})
  add_library(fog::${name} ALIAS fog_${name})
  set_target_properties(fog_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME fog_${name}
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_include_directories(fog_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  fog_project_warnings(fog_${name})
  if(NOT ARG_NO_EXPORT)
    install(TARGETS fog_${name} EXPORT fogscreenTargets
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set(FOG_EXPORTED_TARGETS ${FOG_EXPORTED_TARGETS} fog_${name} CACHE INTERNAL "")
  else()
    install(TARGETS fog_${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  endif()
endfunction()

# fog_test(<name> SOURCES ... LIBS ... [LABELS unit|integration|soak ...] [TIMEOUT s] [RUN_SERIAL])
# One GoogleTest binary; each TEST becomes a ctest entry carrying the labels. RUN_SERIAL: real-time
# tests (an emulated device paced at its real rate) that must not share the 2 CI cores with
# another test, or a starved emulator thread drops a scan as a real scanner never would.
function(fog_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} fog_test_support GTest::gtest GTest::gmock GTest::gtest_main)
  fog_project_warnings(${name})
  set(serial "")
  if(ARG_RUN_SERIAL)
    set(serial RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} ${serial})
endfunction()

# fog_fuzzer(<name> SOURCES ... LIBS ... [CORPUS dir]) builds a libFuzzer target (clang + FOG_FUZZ)
# and registers a short run (label fuzz) and a long run (label fuzz-long, excluded by default).
function(fog_fuzzer name)
  cmake_parse_arguments(ARG "" "CORPUS" "SOURCES;LIBS" ${ARGN})
  if(NOT FOG_FUZZ)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  fog_project_warnings(${name})
  set(work "${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus")
  set(seed_args "")
  if(ARG_CORPUS)
    set(seed_args "${ARG_CORPUS}")
  endif()
  set(fuzz_short_s 20 CACHE STRING "seconds for each default fuzz run")
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   ${CMAKE_SOURCE_DIR}/scripts/run-fuzzer.sh $<TARGET_FILE:${name}> ${work} ${fuzz_short_s} ${seed_args})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT 600)
  add_test(NAME fuzz-long.${name}
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/run-fuzzer.sh $<TARGET_FILE:${name}> ${work} 1800 ${seed_args})
  set_tests_properties(fuzz-long.${name} PROPERTIES LABELS "fuzz-long" TIMEOUT 4000)
endfunction()

# fog_bench(<name> SOURCES ... LIBS ...) builds a Google Benchmark program under bench/.
function(fog_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE FOG_SHARED_DATA_DIR="${FOG_SHARED_DATA_DIR}")
  fog_project_warnings(${name})
endfunction()

# fog_app(<name> SOURCES ... LIBS ...) an installed executable.
function(fog_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  fog_project_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

function(fog_install_package)
  include(CMakePackageConfigHelpers)
  install(EXPORT fogscreenTargets NAMESPACE fog:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fogscreen)
  configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/fogscreenConfig.cmake.in
    ${CMAKE_BINARY_DIR}/fogscreenConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fogscreen)
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/fogscreenConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/fogscreenConfig.cmake ${CMAKE_BINARY_DIR}/fogscreenConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fogscreen)
endfunction()
