include(GoogleTest)

# Shared test helpers: data locations (FOG_TEST_DATA_DIR, FOG_SHARED_DATA_DIR), temp folders.
add_library(fog_test_support STATIC support/test_support.cpp)
target_include_directories(fog_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(fog_test_support PUBLIC fog::core GTest::gtest)
target_compile_definitions(fog_test_support PUBLIC
  FOG_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  FOG_SHARED_DATA_DIR="${FOG_SHARED_DATA_DIR}"
  FOG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FOG_BINARY_DIR="${CMAKE_BINARY_DIR}")
fog_project_warnings(fog_test_support)

foreach(module IN LISTS FOG_MODULES ITEMS integration)
  add_subdirectory(${module})
endforeach()
