# The fogscreen app: one cmd_<name>.cpp per sub-command, each registering itself (command.hpp),
# plus app_support.cpp: what render, run and demo share (scene loading, the live runtime loop).
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
set(app_libs CLI11::CLI11)
foreach(module IN LISTS FOG_MODULES)
  if(TARGET fog_${module})
    list(APPEND app_libs fog::${module})
  endif()
endforeach()
fog_app(fogscreen SOURCES main.cpp app_support.cpp ${command_sources} LIBS ${app_libs} ${FOG_APP_EXTRA_LIBS})
# The live runtime: GLFW for key input on its windows; `demo` writes its video and PNG frames
# with OpenCV. Only the app links these; the libraries keep them private or do without.
target_link_libraries(fogscreen PRIVATE glfw opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
# Where the bundled default installation is generated (see scenes/CMakeLists.txt).
target_compile_definitions(fogscreen PRIVATE
  FOG_BUILD_CONTENT_DIR="${CMAKE_BINARY_DIR}/content"
  FOG_INSTALL_CONTENT_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fogscreen/content")
# `render` builds the models of scenes that name acquisition data sets when the library exists.
if(TARGET fog_reconstruction)
  target_compile_definitions(fogscreen PRIVATE FOG_HAVE_RECONSTRUCTION=1)
endif()
# `run` warns about calibration files made for other devices (fog::calibration's check).
if(TARGET fog_calibration)
  target_compile_definitions(fogscreen PRIVATE FOG_HAVE_CALIBRATION=1)
endif()
