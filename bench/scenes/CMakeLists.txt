fog_bench(bench_model_load SOURCES model_load_bench.cpp LIBS fog::scenes fog::core)
