# viewer: projection math, two-sided view planning, GL renderer, window and off-screen presenters
# (one compositor), the window/input layer.
fog_module(viewer)
# OSMesa and GLFW stay private: every GL call goes through the per-context function table
# (src/gl_functions.hpp), so nothing links libGL/libOpenGL directly, and no GLFW type leaves the
# library (gl_context.hpp hands out neutral input events).
target_link_libraries(fog_viewer
  PUBLIC fog::core fog::scenes
  PRIVATE PkgConfig::OSMESA glfw PkgConfig::STB fmt::fmt)
