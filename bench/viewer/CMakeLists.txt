# Renderer frame times on the off-screen (llvmpipe) context: our pipeline vs. a bare draw of the
# same data, LOD clouds at one budget. The bare path needs the private GL table, hence src/.
fog_bench(viewer_render_bench SOURCES render_bench.cpp LIBS fog::viewer fog::scenes)
target_include_directories(viewer_render_bench PRIVATE ${CMAKE_SOURCE_DIR}/viewer/src)
# The frame-deadline point budget: frame time against the target while one LOD cloud grows from
# 1 M to 20 M points (docs/rendering.md, "Frame-deadline point budget").
fog_bench(viewer_deadline_bench SOURCES deadline_bench.cpp LIBS fog::viewer fog::scenes)
