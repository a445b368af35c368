# The cluster mode's per-frame sync cost (state broadcast + swap barrier), run under mpirun with
# 2 and 4 ranks by run.sh; figures in README.md.
add_executable(bench_cluster_sync cluster_sync_bench.cpp)
target_link_libraries(bench_cluster_sync PRIVATE fog::cluster)
fog_project_warnings(bench_cluster_sync)
