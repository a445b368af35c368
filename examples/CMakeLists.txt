# Example exhibits built on fog::runtime. Built in the tree, and on their own against an installed
# fogscreen (tests/integration/install_consumer_test.cmake configures this folder alone):
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-examples
if(NOT TARGET fog::runtime)
  cmake_minimum_required(VERSION 3.25)
  project(fogscreen_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(fogscreen 0.1 REQUIRED)
endif()

foreach(example hotspots attract_loop)
  add_executable(fog_example_${example} ${example}/main.cpp)
  target_link_libraries(fog_example_${example} PRIVATE fog::runtime)
  if(COMMAND fog_project_warnings)
    fog_project_warnings(fog_example_${example})
  endif()
endforeach()
