# Laser part of the reconstruction benchmarks: NDT scan matching and map building on the Radish
# logs of ../shared/data/lms (FOG_SHARED_DATA_DIR; skipped with a message where absent).
fog_bench(bench_laser SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/laser_bench.cpp LIBS fog::reconstruction)
