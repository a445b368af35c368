fog_test(core_test SOURCES config_test.cpp strings_test.cpp geometry_test.cpp file_test.cpp eye_path_test.cpp
                 carmen_test.cpp hostile_input_test.cpp big_arrays_test.cpp
         LIBS fog::core ZLIB::ZLIB LABELS unit)
fog_fuzzer(fuzz_carmen SOURCES fuzz_carmen.cpp LIBS fog::core CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/carmen)
fog_fuzzer(fuzz_gzip SOURCES fuzz_gzip.cpp LIBS fog::core CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/gzip)
fog_test(core_file_read_test SOURCES file_read_test.cpp LIBS fog::core LABELS unit)
