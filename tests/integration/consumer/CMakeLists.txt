# A tiny outside project: proves that an installed fogscreen is usable with find_package alone.
cmake_minimum_required(VERSION 3.25)
project(fog_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(fogscreen 0.1 REQUIRED)
add_executable(fog_consumer main.cpp)
target_link_libraries(fog_consumer PRIVATE fog::scenes fog::reconstruction)
