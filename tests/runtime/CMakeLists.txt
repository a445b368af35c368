# fog::runtime in-process: frames driven with a simulated clock, fake head and scan sources
# (through the real touch pipeline) and the null presenter; no child process.
fog_test(runtime_test SOURCES runtime_test.cpp runtime_films_touch_test.cpp runtime_fakes.cpp LIBS fog::runtime)
# Two runtimes of a cluster job in one process (an in-process FrameSync; MPI jobs: tests/cluster).
fog_test(runtime_cluster_test SOURCES runtime_cluster_test.cpp runtime_fakes.cpp LIBS fog::runtime LABELS unit)
target_include_directories(runtime_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../touch)
target_include_directories(runtime_cluster_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../touch)
# fogscreen check: check_site per problem in-process, device logs, and the command's exit codes.
fog_test(check_test SOURCES check_test.cpp LIBS fog::runtime LABELS unit)
target_compile_definitions(check_test PRIVATE FOG_APP="$<TARGET_FILE:fogscreen>")
add_dependencies(check_test fogscreen)
# The same harness with the off-screen presenter (OSMesa): what exhibits draw, per side.
fog_test(runtime_drawing_test SOURCES runtime_drawing_test.cpp runtime_fakes.cpp LIBS fog::runtime LABELS integration)
target_include_directories(runtime_drawing_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../touch)
# The demo's two visitors through the LMS200 emulator (a pty) and the real driver, null presenter:
# simultaneous touches from both sides and their attribution (8 s of real time).
fog_test(runtime_demo_test SOURCES demo_script_test.cpp LIBS fog::runtime LABELS integration TIMEOUT 120)
target_compile_definitions(runtime_demo_test PRIVATE FOG_CONTENT_DIR="${CMAKE_BINARY_DIR}/content")
add_dependencies(runtime_demo_test fog_default_content)
# The example exhibits off-screen, with the emulated scanner and visitors of their scripts.
fog_test(runtime_examples_test SOURCES examples_test.cpp LIBS fog::runtime LABELS integration)
target_compile_definitions(runtime_examples_test PRIVATE
  FOG_EXAMPLE_HOTSPOTS="$<TARGET_FILE:fog_example_hotspots>"
  FOG_EXAMPLE_ATTRACT_LOOP="$<TARGET_FILE:fog_example_attract_loop>")
add_dependencies(runtime_examples_test fog_example_hotspots fog_example_attract_loop fog_default_content)

find_program(FOG_XVFB_RUN xvfb-run)
# The live runtime as the app runs it: the off-screen demo with its emulated devices (video,
# frames, scanner unplug) and `fogscreen run` in a preview window (skips without a display, so
# ctest runs it once more under xvfb-run), plus a memory/frame-time soak of the demo.
set(_runtime_defs FOG_APP="$<TARGET_FILE:fogscreen>" FOG_CONTENT_DIR="${CMAKE_BINARY_DIR}/content")
fog_test(runtime_app_test
  SOURCES app_test.cpp
  LIBS fog::viewer opencv_core opencv_videoio
  LABELS integration TIMEOUT 600)
target_compile_definitions(runtime_app_test PRIVATE ${_runtime_defs})
add_dependencies(runtime_app_test fogscreen fog_default_content)
# The command line's conventions (docs/cli.md): sub-command and option errors, help, version,
# range checks, output paths checked first, plain progress in logs; plus fog::Progress in-process.
fog_test(runtime_cli_test SOURCES cli_test.cpp LIBS fog::viewer fog::site LABELS integration)
target_compile_definitions(runtime_cli_test PRIVATE ${_runtime_defs})
add_dependencies(runtime_cli_test fogscreen fog_default_content)
if(FOG_XVFB_RUN)
  add_test(NAME runtime.app_under_xvfb
           COMMAND ${FOG_XVFB_RUN} -a -s "-screen 0 1920x1200x24"
                   $<TARGET_FILE:runtime_app_test> --gtest_filter=RuntimeRun.*)
  set_tests_properties(runtime.app_under_xvfb PROPERTIES LABELS integration TIMEOUT 600)
endif()
# The same soak, short by default (10 s: past the switch to the second scene), long (10 minutes
# of exhibit time) with label soak.
foreach(_soak IN ITEMS "short;10;integration;ShortRunStaysFlat" "long;600;soak;LongRunStaysFlat")
  list(GET _soak 0 _name)
  list(GET _soak 1 _seconds)
  list(GET _soak 2 _label)
  list(GET _soak 3 _test)
  fog_test(runtime_app_soak_${_name}_test
    SOURCES app_soak_test.cpp
    LIBS fog::viewer nlohmann_json::nlohmann_json
    LABELS ${_label} TIMEOUT 7200)
  target_compile_definitions(runtime_app_soak_${_name}_test PRIVATE ${_runtime_defs} FOG_SOAK_SECONDS=${_seconds}
                                                                    FOG_SOAK_TEST_NAME=${_test})
  add_dependencies(runtime_app_soak_${_name}_test fogscreen fog_default_content)
endforeach()
