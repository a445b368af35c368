fog_test(core_test SOURCES config_test.cpp strings_test.cpp geometry_test.cpp file_test.cpp eye_path_test.cpp
         LIBS fog::core ZLIB::ZLIB LABELS unit)
