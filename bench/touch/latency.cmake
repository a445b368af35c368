# Touch latency end to end: a telegram's last byte on the emulator's pty to the TUIO bundle's
# kernel receive stamp on loopback, without and with a finger (docs/touch.md).
fog_bench(bench_touch_latency SOURCES ${CMAKE_CURRENT_LIST_DIR}/touch_latency_bench.cpp LIBS fog::touch fog::runtime)
