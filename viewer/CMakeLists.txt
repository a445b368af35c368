# viewer: projection math, two-sided view planning, GL renderer, outputs; the fogscreen app.
file(GLOB_RECURSE _viewer_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
if(_viewer_sources)
  fog_module(viewer)
  # OSMesa and GLFW stay private: every GL call goes through the per-context function table
  # (src/gl_functions.hpp), so nothing links libGL/libOpenGL directly.
  target_link_libraries(fog_viewer
    PUBLIC fog::core fog::scenes
    PRIVATE PkgConfig::OSMESA glfw PkgConfig::STB)
endif()
add_subdirectory(app)
