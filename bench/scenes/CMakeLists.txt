# Model loading against yardsticks: bench_load_one is fogscreen's side (and the read() yardstick);
# build_peers.sh builds the peer readers' adapters against their checkouts; load_bench.py runs all
# of them over any files in interleaved rounds and reports medians and ratios.
add_executable(bench_load_one load_one.cpp)
target_link_libraries(bench_load_one PRIVATE fog::scenes fog::core)
fog_project_warnings(bench_load_one)
