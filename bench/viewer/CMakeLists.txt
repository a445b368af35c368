# Renderer frame times on the off-screen (llvmpipe) context: our pipeline vs. a bare draw of the
# same data, LOD clouds at one budget. The bare path needs the private GL table, hence src/.
fog_bench(viewer_render_bench SOURCES render_bench.cpp LIBS fog::viewer fog::scenes)
target_include_directories(viewer_render_bench PRIVATE ${CMAKE_SOURCE_DIR}/viewer/src)
