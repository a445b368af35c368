# fogscreen: runtime for interactive walk-through FogScreen exhibits.
cmake_minimum_required(VERSION 3.25)
project(fogscreen VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(FOG_WERROR "Treat warnings in project code as errors" ON)
option(FOG_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FOG_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FOG_BUILD_TESTS "Build the tests" ON)
option(FOG_BUILD_BENCH "Build the benchmarks" ON)
set(FOG_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real recorded test data (../shared/data); tests skip where it is absent")

# ccache, when installed, makes rebuilds of a second tree (the ASan one, CI's fresh clone on the
# same machine, a work tree) cheap. Paths are rewritten relative to the source folder so two clones
# share the cache.
find_program(FOG_CCACHE ccache)
if(FOG_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1 ${FOG_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_C_COMPILER_LAUNCHER})
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(FogHelpers)
include(FogDependencies)

set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)

if(FOG_FUZZ)
  # Coverage instrumentation in every library too, so the fuzzers are guided by the parsers' own
  # branches, not only by their harness (the harness itself links with -fsanitize=fuzzer).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(FOG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The cluster mode (several machines, one MPI job; docs/cluster.md): optional, on by default when
# FindMPI finds an MPI C library. Without it the single-process runtime is unchanged (the cluster
# module then builds only its frame state, fog::cluster_state).
find_package(MPI COMPONENTS C QUIET)
option(FOG_WITH_MPI "Build fog::cluster (MPI frame-state sync for several machines)" ${MPI_C_FOUND})
if(FOG_WITH_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "FOG_WITH_MPI is ON but no MPI C library was found (apt-get install libopenmpi-dev openmpi-bin)")
endif()

# Modules in dependency order (arrows point one way: see docs/architecture.md), then the apps
# (thin programs over the libraries) and the example exhibits built on fog::runtime.
set(FOG_MODULES core scenes tracking touch calibration reconstruction viewer cluster runtime)
foreach(module IN LISTS FOG_MODULES)
  add_subdirectory(${module})
endforeach()
add_subdirectory(apps/fogscreen)
add_subdirectory(apps/fogscreen-calibrate)
add_subdirectory(examples)

if(FOG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FOG_BUILD_BENCH)
  add_subdirectory(bench)
endif()

fog_install_package()
