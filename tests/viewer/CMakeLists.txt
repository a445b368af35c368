# viewer tests: projection math, view planning, LOD, images (unit); OSMesa renders with
# geometric and golden-image checks, GLFW windows, `fogscreen render` (integration).
fog_test(viewer_unit_test
  SOURCES projection_test.cpp view_planner_test.cpp lod_test.cpp image_test.cpp
  LIBS fog::viewer fog::scenes
  LABELS unit TIMEOUT 120)

fog_test(viewer_render_test
  SOURCES render_test.cpp render_fixtures.cpp hostile_render_test.cpp
  LIBS fog::viewer fog::scenes
  LABELS integration TIMEOUT 300)
target_compile_definitions(viewer_render_test PRIVATE
  FOG_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")

# Window tests skip without a display; under CI they run once more inside xvfb-run.
fog_test(viewer_window_test
  SOURCES window_test.cpp render_fixtures.cpp
  LIBS fog::viewer fog::scenes
  LABELS integration TIMEOUT 120)
find_program(FOG_XVFB_RUN xvfb-run)
if(FOG_XVFB_RUN)
  add_test(NAME viewer.window_under_xvfb
           COMMAND ${FOG_XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:viewer_window_test>)
  set_tests_properties(viewer.window_under_xvfb PROPERTIES LABELS integration TIMEOUT 180)
endif()

# The command line end to end on the bundled installation, from both sides.
if(TARGET fogscreen AND TARGET fog_default_content)
  add_test(NAME viewer.fogscreen_render_default
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:fogscreen> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/render-default
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/render_default.cmake)
  set_tests_properties(viewer.fogscreen_render_default PROPERTIES LABELS integration TIMEOUT 300)
endif()

fog_fuzzer(viewer_lod_cache_fuzzer SOURCES lod_cache_fuzzer.cpp LIBS fog::viewer
           CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus/lod_cache)

# The interaction logic of the live runtime (picking, drags from both sides, pinch, taps, keys,
# idle reset) and the HUD text renderer: no GL, no devices.
fog_test(viewer_interaction_test
  SOURCES interaction_test.cpp hud_test.cpp
  LIBS fog::viewer
  LABELS unit TIMEOUT 60)

# The live runtime as the app runs it: the off-screen demo with its emulated devices (video,
# frames, scanner unplug) and `fogscreen run` in a preview window (skips without a display, so
# ctest runs it once more under xvfb-run), plus a memory/frame-time soak of the demo.
if(TARGET fogscreen AND TARGET fog_default_content)
  set(_runtime_defs FOG_APP="$<TARGET_FILE:fogscreen>" FOG_CONTENT_DIR="${CMAKE_BINARY_DIR}/content")
  fog_test(viewer_runtime_test
    SOURCES runtime_test.cpp
    LIBS fog::viewer opencv_core opencv_videoio
    LABELS integration TIMEOUT 600)
  target_compile_definitions(viewer_runtime_test PRIVATE ${_runtime_defs})
  add_dependencies(viewer_runtime_test fogscreen fog_default_content)
  if(FOG_XVFB_RUN)
    add_test(NAME viewer.runtime_under_xvfb
             COMMAND ${FOG_XVFB_RUN} -a -s "-screen 0 1920x1200x24"
                     $<TARGET_FILE:viewer_runtime_test> --gtest_filter=RuntimeRun.*)
    set_tests_properties(viewer.runtime_under_xvfb PROPERTIES LABELS integration TIMEOUT 600)
  endif()
  # The same soak, short by default (10 s: past the switch to the second scene), long (10 minutes
  # of exhibit time) with label soak.
  foreach(_soak IN ITEMS "short;10;integration;ShortRunStaysFlat" "long;600;soak;LongRunStaysFlat")
    list(GET _soak 0 _name)
    list(GET _soak 1 _seconds)
    list(GET _soak 2 _label)
    list(GET _soak 3 _test)
    fog_test(viewer_runtime_soak_${_name}_test
      SOURCES runtime_soak_test.cpp
      LIBS fog::viewer nlohmann_json::nlohmann_json
      LABELS ${_label} TIMEOUT 7200)
    target_compile_definitions(viewer_runtime_soak_${_name}_test PRIVATE ${_runtime_defs} FOG_SOAK_SECONDS=${_seconds}
                                                                      FOG_SOAK_TEST_NAME=${_test})
    add_dependencies(viewer_runtime_soak_${_name}_test fogscreen fog_default_content)
  endforeach()
endif()
