# Laser part of the reconstruction tests: localization (localization.cmake) and the laser flow on
# a small simulated acquisition run (integration).
include(${CMAKE_CURRENT_SOURCE_DIR}/localization.cmake)
fog_test(laser_flow_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/laser_flow_test.cpp
         LIBS fog::reconstruction LABELS integration TIMEOUT 300)
