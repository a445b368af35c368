# viewer tests: projection math, view planning, LOD, images (unit); OSMesa renders with
# geometric and golden-image checks, GLFW windows, `fogscreen render` (integration).
fog_test(viewer_unit_test
  SOURCES projection_test.cpp view_planner_test.cpp lod_test.cpp image_test.cpp frame_budget_test.cpp
  LIBS fog::viewer fog::scenes
  LABELS unit TIMEOUT 120)

fog_test(viewer_render_test
  SOURCES render_test.cpp render_fixtures.cpp hostile_render_test.cpp reprojection_test.cpp scene_upload_test.cpp
  LIBS fog::viewer fog::scenes
  LABELS integration TIMEOUT 300)
target_compile_definitions(viewer_render_test PRIVATE
  FOG_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")

# Several films in one room (issue #18): the three-film site's markers in R on every output.
fog_test(viewer_films_test
  SOURCES films_render_test.cpp render_fixtures.cpp
  LIBS fog::viewer fog::scenes
  LABELS integration TIMEOUT 120)

# Scene entries' units / up_axis / fit against the default eyes: warnings, clip planes, and the
# real models of ../shared/data/models rendered from both sides (skips without the data).
fog_test(viewer_placement_test
  SOURCES placement_test.cpp render_fixtures.cpp
  LIBS fog::viewer fog::scenes
  LABELS integration TIMEOUT 300)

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
add_test(NAME viewer.fogscreen_render_default
         COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:fogscreen> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/render-default
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/render_default.cmake)
set_tests_properties(viewer.fogscreen_render_default PROPERTIES LABELS integration TIMEOUT 300)

fog_fuzzer(viewer_lod_cache_fuzzer SOURCES lod_cache_fuzzer.cpp LIBS fog::viewer
           CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus/lod_cache)

# The interaction logic of the live runtime (picking, drags from both sides, pinch, taps, keys,
# idle reset) and the HUD text renderer: no GL, no devices.
fog_test(viewer_interaction_test
  SOURCES interaction_test.cpp hud_test.cpp
  LIBS fog::viewer
  LABELS unit TIMEOUT 60)
