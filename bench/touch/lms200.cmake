# LMS200 driver benchmarks: decode throughput vs. the scanner's telegram rate, and the latency
# from a telegram's last byte on the emulator's pty to the scan handed out by the driver.
fog_bench(bench_lms200 SOURCES ${CMAKE_CURRENT_LIST_DIR}/lms200_bench.cpp LIBS fog::touch)
