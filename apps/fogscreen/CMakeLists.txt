# The fogscreen app: one cmd_<name>.cpp per sub-command, each registering itself (command.hpp) and
# parsing its options before it calls the libraries. Start-up stays light by keeping heavy links
# out of the executable (docs/architecture.md, "Apps"): the executable holds main.cpp and the
# commands that need only fog::scenes; the others are built into command modules (shared objects
# loaded by main.cpp only when one of their commands is named):
#   fogscreen-devices.so scan, emulate-lms200, touch, track (fog::site: the touch and tracking
#                        libraries and the installation reader; a camera source opens OpenCV
#                        only when one is configured)
#   fogscreen-full.so    every other cmd_*.cpp (fog::runtime, calibration, reconstruction, OpenCV's
#                        video writer in frame_sinks.cpp); a new cmd_<name>.cpp lands here
set(FOG_APP_BUILTIN_COMMANDS info)
set(FOG_APP_DEVICE_COMMANDS scan emulate_lms200 touch track)
set(FOG_MODULE_DESTINATION ${CMAKE_INSTALL_LIBDIR}/fogscreen)
file(RELATIVE_PATH _module_dir ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/fogscreen)

file(GLOB _command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
set(_builtin_sources)
set(_device_sources)
set(_full_sources)
set(_places "")
foreach(_source IN LISTS _command_sources)
  get_filename_component(_stem ${_source} NAME_WE)
  string(REGEX REPLACE "^cmd_" "" _ident ${_stem})
  string(REPLACE "_" "-" _name ${_ident})
  if(_ident IN_LIST FOG_APP_BUILTIN_COMMANDS)
    list(APPEND _builtin_sources ${_source})
    set(_module "")
  elseif(_ident IN_LIST FOG_APP_DEVICE_COMMANDS)
    list(APPEND _device_sources ${_source})
    set(_module fogscreen-devices)
  else()
    list(APPEND _full_sources ${_source})
    set(_module fogscreen-full)
  endif()
  string(APPEND _places "{\"${_name}\", \"${_module}\"},\n")
endforeach()
# Which module holds which command, for main.cpp to load only the one named (modules.cpp).
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/command_places.inc CONTENT "${_places}")

fog_app(fogscreen SOURCES main.cpp modules.cpp command.cpp ${_builtin_sources}
        LIBS CLI11::CLI11 fog::scenes ${CMAKE_DL_LIBS})
target_include_directories(fogscreen PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(fogscreen PRIVATE FOG_VERSION="${PROJECT_VERSION}" FOG_MODULE_DIR="${_module_dir}")

# A command module: a MODULE library with only fogscreen_module_commands() exported, beside the
# executable in the build tree, in ${FOG_MODULE_DESTINATION} when installed (found relative to the
# executable, so an installed tree can be moved).
function(fog_command_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE module_entry.cpp command.cpp ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE CLI11::CLI11 ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                           INSTALL_RPATH "$ORIGIN/..")
  fog_project_warnings(${name})
  install(TARGETS ${name} LIBRARY DESTINATION ${FOG_MODULE_DESTINATION})
  # Building `fogscreen` builds every command it can run (scripts, tests and installs name only it).
  add_dependencies(fogscreen ${name})
endfunction()
fog_command_module(fogscreen-devices SOURCES ${_device_sources} LIBS fog::site)
add_dependencies(fogscreen-devices fog_tracking_camera)  # `track` with a camera opens it
fog_command_module(fogscreen-full SOURCES frame_sinks.cpp cluster_mode.cpp ${_full_sources}
                   LIBS fog::runtime fog::calibration fog::reconstruction opencv_core opencv_imgproc opencv_videoio)
if(FOG_WITH_MPI)
  # run --cluster / demo --cluster (cluster_mode.cpp); without MPI they say the build has none.
  target_link_libraries(fogscreen-full PRIVATE fog::cluster)
  target_compile_definitions(fogscreen-full PRIVATE FOG_WITH_MPI=1)
endif()

# The bundled installation's second scene (scenes/default/building.json) shows the acquired
# building: a simulated acquisition run through the synthetic building, its laser-flow model
# built once here into the data set's cache (the runtime reads the cache, or rebuilds it through
# the linked library when the data set is newer). Sparser than the simulate-acquisition defaults
# (12.5 sweeps/s, 24 small panoramas) to keep the content small.
option(FOG_DEMO_ACQUISITION "Simulate and reconstruct the demo's acquired building at build time" ON)
if(FOG_DEMO_ACQUISITION)
  set(FOG_DEMO_DATASET ${CMAKE_BINARY_DIR}/content/default/acquisition)
  add_custom_command(
    OUTPUT ${FOG_DEMO_DATASET}/cache/laser.ply
    COMMAND fogscreen simulate-acquisition --out ${FOG_DEMO_DATASET} --panoramas 24 --size 500 --rate 12.5
    COMMAND fogscreen reconstruct ${FOG_DEMO_DATASET} --flow laser --out ${FOG_DEMO_DATASET}/cache/laser.ply
    DEPENDS ${CMAKE_CURRENT_LIST_FILE}
    COMMENT "Simulating the demo's acquisition run and building its laser model")
  # Made once (about 30 s), not after every relink of fogscreen: delete the folder to remake it
  # with changed simulation or flow code (the runtime rebuilds a stale cache by itself only when
  # the data set is newer).
  add_custom_target(fog_demo_acquisition ALL DEPENDS ${FOG_DEMO_DATASET}/cache/laser.ply)
  add_dependencies(fog_demo_acquisition fogscreen)
endif()
