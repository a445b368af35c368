# Model loading against yardsticks: bench_load_one is fogscreen's side (and the read() yardstick);
# build_peers.sh builds the peer readers' adapters against their checkouts; load_bench.py runs all
# of them over any files in interleaved rounds and reports medians and ratios.
add_executable(bench_load_one load_one.cpp)
target_link_libraries(bench_load_one PRIVATE fog::scenes fog::core)
fog_project_warnings(bench_load_one)

# LOD preparation of a big cloud (viewer/src/lod.cpp): bench_lod_build FILE [repeats].
add_executable(bench_lod_build lod_build.cpp)
target_link_libraries(bench_lod_build PRIVATE fog::viewer fog::scenes)
fog_project_warnings(bench_lod_build)
