# Tests of the LMS200 protocol, driver and emulator (included by tests/touch/CMakeLists.txt).
fog_test(lms200_unit_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/lms200_protocol_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/lms200_world_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/lms200_usb_test.cpp
  LIBS fog::touch
  LABELS unit TIMEOUT 120)
# The CARMEN reader is private to touch/src/lms200 (reconstruction has its own); tests reach it.
target_include_directories(lms200_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/touch/src)

# The driver through the emulator's pty (integration: ptys and real time).
fog_test(lms200_session_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/lms200_session_test.cpp
  LIBS fog::touch
  LABELS integration TIMEOUT 240 RUN_SERIAL)

# The same streaming checks for the full 10 minutes (label soak, excluded by default).
fog_test(lms200_soak_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/lms200_session_test.cpp
  LIBS fog::touch
  LABELS soak TIMEOUT 900)
target_compile_definitions(lms200_soak_tests PRIVATE FOG_LMS200_SOAK=1)

# libFuzzer target for the telegram stream parser (asan preset; short run by default, long behind fuzz-long).
fog_fuzzer(fuzz_lms200_stream SOURCES ${CMAKE_CURRENT_LIST_DIR}/fuzz/fuzz_lms200_stream.cpp LIBS fog::touch
           CORPUS ${CMAKE_CURRENT_LIST_DIR}/fuzz/corpus_lms200_stream)
