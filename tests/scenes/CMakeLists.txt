fog_test(scenes_test SOURCES ply_test.cpp pcd_test.cpp obj_gltf_test.cpp installation_test.cpp films_test.cpp scene_test.cpp
         shared_models_test.cpp default_content_test.cpp hostile_scene_test.cpp placement_test.cpp
         LIBS fog::scenes PkgConfig::STB ZLIB::ZLIB LABELS unit)
# The loaders' fast paths (threads, word-wise copies, number parsing) against reference decodings.
fog_test(scenes_fast_paths_test SOURCES load_fast_paths_test.cpp LIBS fog::scenes LABELS unit)
# The tool as a user runs it: counts of every real model through `fogscreen info --json`.
add_test(NAME scenes.info_cli COMMAND ${CMAKE_COMMAND}
         -DFOGSCREEN=$<TARGET_FILE:fogscreen> -DDATA=${FOG_SHARED_DATA_DIR}/models
         -P ${CMAKE_CURRENT_SOURCE_DIR}/info_cli_test.cmake)
set_tests_properties(scenes.info_cli PROPERTIES LABELS integration)

foreach(format ply pcd obj gltf)
  fog_fuzzer(fuzz_${format} SOURCES fuzz_${format}.cpp LIBS fog::scenes CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/${format})
endforeach()
fog_fuzzer(fuzz_installation SOURCES fuzz_installation.cpp LIBS fog::scenes
           CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/installation)
fog_fuzzer(fuzz_png SOURCES fuzz_png.cpp LIBS fog::scenes CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/png)
