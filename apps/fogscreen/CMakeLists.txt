# The fogscreen app: one cmd_<name>.cpp per sub-command, each registering itself (command.hpp) and
# parsing its options before it calls the libraries; frame_sinks.cpp writes the off-screen runs'
# PNGs and video (OpenCV's video writer is linked by the app alone).
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
fog_app(fogscreen SOURCES main.cpp frame_sinks.cpp ${command_sources}
        LIBS CLI11::CLI11 fog::runtime fog::calibration fog::reconstruction opencv_core opencv_imgproc opencv_videoio)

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
