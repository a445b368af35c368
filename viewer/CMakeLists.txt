# viewer: projection math, two-sided view planning, GL renderer, outputs; the fogscreen app.
file(GLOB_RECURSE _viewer_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
if(_viewer_sources)
  fog_module(viewer)
endif()
add_subdirectory(app)
